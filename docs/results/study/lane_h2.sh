#!/usr/bin/env bash
# Lane H2 (core 1): after lane H1, SAC frozen 64 px seed 1 (stopped at 30k) resumed to 100k: the paper's 100k column.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
while pgrep -f lane_h1.sh >/dev/null; do sleep 10; done
ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__60k__s1 $L/e1_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pretrain/encoder.pt --steps 100000 --eval-freq 5000 --seed 1 --threads 1
log "lane H2 done"
