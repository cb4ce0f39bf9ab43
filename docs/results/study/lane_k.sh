#!/usr/bin/env bash
# Lane K: after PID $1, ObjectPush SAC frozen + extended feature, seeds ${SEEDS} (40k); then the
# 3-frame-stack encoder run(s) of lane J, seeds ${FS_SEEDS}.
EXP=/work/exp2  # this session's snapshot
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
for s in ${SEEDS}; do
  ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile_and_feature__s$s $L/k_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pretrain/encoder.pt --obs-mode visuotactile_and_feature --steps 40000 --eval-freq 5000 --seed $s --threads 1
done
for s in ${FS_SEEDS}; do
  ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__3-frame-stack__s$s $L/k_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pretrain_fs3/encoder.pt --frame-stack 3 --variant "3-frame stack" --steps 40000 --eval-freq 5000 --seed $s --threads 1
done
log "lane K done"
