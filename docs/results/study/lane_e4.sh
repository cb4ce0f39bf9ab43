#!/usr/bin/env bash
# Lane E4 (core 0): after seed 1 (PID $1) ends, SAC frozen 64 px seed 0 to 60k.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__60k__s1 $L/e1_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pretrain/encoder.pt --steps 60000 --eval-freq 5000 --seed 1 --threads 1
ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__60k__s0 $L/e4_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pretrain/encoder.pt --steps 60000 --eval-freq 5000 --seed 0 --threads 1
log "lane E4 done"
