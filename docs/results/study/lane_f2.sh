#!/usr/bin/env bash
# Lane F2 (core 0): ObjectPush at 128 px, SAC frozen, seed 1 to 40k.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__128px__s1 $L/f2_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --image-size 128 --encoder $P/pretrain128/encoder.pt --variant 128px --steps 40000 --eval-freq 5000 --seed 1 --threads 1
log "lane F2 done"
