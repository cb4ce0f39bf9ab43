#!/usr/bin/env bash
# Lane E3 (core 1): after the 128 px run (PID $1) is stopped, SAC frozen 64 px seed 2 to 60k.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__60k__s2 $L/e3_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pretrain/encoder.pt --steps 60000 --eval-freq 5000 --seed 2 --threads 1
log "lane E3 done"
