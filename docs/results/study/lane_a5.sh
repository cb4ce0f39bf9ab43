#!/usr/bin/env bash
# Lane A, last (core 0): waits for PID $1 (visual-only seed 1), then tactile-only seed 2.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 "$1" 2>/dev/null; do sleep 10; done
SAC="--config rl/edge_follow_sac.yaml --algo sac --mode frozen --steps 20000 --eval-freq 5000"
ft $R/m2r-EdgeFollow-v0__sac__frozen__tactile__s2 $L/a_ft.log $SAC --encoder $P/pre_tactile/encoder.pt --obs-mode tactile --seed 2
log "lane A5 done"
