#!/usr/bin/env bash
# Lane I2 (core 0): ObjectPush, SAC on the frozen default encoder with Tactile Gym 2's extended feature
# (obs mode visuotactile_and_feature: + TCP and goal pose), seeds ${SEEDS:-0}, 40k.
EXP=/work/exp2  # this session's snapshot
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
for s in ${SEEDS:-0}; do
  ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile_and_feature__s$s $L/i2_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pretrain/encoder.pt --obs-mode visuotactile_and_feature --steps 40000 --eval-freq 5000 --seed $s --threads 1
done
log "lane I2 done"
