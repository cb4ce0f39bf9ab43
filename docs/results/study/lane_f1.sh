#!/usr/bin/env bash
# Lane F1 (core 1): ObjectPush at 128 px, SAC frozen: seed 0 resumed from 20k to 40k, then seed 2 to 40k.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
for s in 0 2; do
  ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__128px__s$s $L/f_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --image-size 128 --encoder $P/pretrain128/encoder.pt --variant 128px --steps 40000 --eval-freq 5000 --seed $s --threads 1
done
log "lane F1 done"
