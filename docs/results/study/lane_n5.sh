#!/usr/bin/env bash
# Lane N5 (core 0, after lane N3's PID $1): the fine-tuning SAC run continued from 15k to 20k.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
log "continue finetune to 20k"
m2r finetune --out $R/m2r-EdgeFollow-v0__sac__finetune__visuotactile__batch-64__s0 --resume --steps 20000 >>$L/n3_ft.log 2>&1
log "lane N5 done rc=$?"
