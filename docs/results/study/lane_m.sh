#!/usr/bin/env bash
# Lane M: after PID $1, continue the ObjectPush extended-feature runs of seeds ${SEEDS} from 40k to 60k
# (`--resume --steps 60000`); then, if FS=1, the 3-frame-stack encoder run (seed 0) to ${FS_STEPS:-30000}.
EXP=/work/exp2  # this session's snapshot
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
for s in ${SEEDS}; do
  log "continue s$s to 60k"
  m2r finetune --out $R/m2r-ObjectPush-v0__sac__frozen__visuotactile_and_feature__s$s --resume --steps 60000 >>$L/m_ft.log 2>&1
  log "end s$s rc=$?"
done
if [ "${FS:-0}" = 1 ]; then
  ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__3-frame-stack__s0 $L/m_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pretrain_fs3/encoder.pt --frame-stack 3 --variant "3-frame stack" --steps ${FS_STEPS:-30000} --eval-freq 5000 --seed 0 --threads 1
fi
log "lane M done"
