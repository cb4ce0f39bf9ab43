#!/usr/bin/env bash
# Lane R1 (core 0, after lane Q1's PID $1): seed 1 of SAC fine-tuning the pretrained encoder at batch 64
# continued from 15k to 20k (the 20k column of the pretrain-then-fine-tune row on 3 seeds).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
run=$R/m2r-EdgeFollow-v0__sac__finetune__visuotactile__batch-64__s1
log "continue $run to 20k"; m2r finetune --out $run --resume --steps 20000 >>$L/r1_continue.log 2>&1; log "end rc=$?"
log "lane R1 done"
