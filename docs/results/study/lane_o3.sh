#!/usr/bin/env bash
# Lane O3 (core 0, after lane O1's PID $1): plain SAC from pixels (the encoder trained by the critic alone, no
# augmentation, no contrastive term) on EdgeFollow at batch 64, seed 0, to STEPS (10k).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
ft $R/m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64__s0 $L/o3_ft.log --config rl/edge_follow_sac.yaml --algo sac --mode scratch --steps ${STEPS:-10000} --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 0 --threads 1
log "lane O3 done"
