#!/usr/bin/env bash
# Lane N3 (core 0, after lane N1's PID $1): SAC fine-tuning the default pretrained encoder on EdgeFollow, batch 64, seed 0.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
ft $R/m2r-EdgeFollow-v0__sac__finetune__visuotactile__batch-64__s0 $L/n3_ft.log --config rl/edge_follow_sac.yaml --algo sac --mode finetune --encoder $P/pretrain/encoder.pt --steps ${STEPS:-15000} --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 0 --threads 1
log "lane N3 done"
