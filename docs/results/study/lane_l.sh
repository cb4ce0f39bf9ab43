#!/usr/bin/env bash
# Lane L: after PID $1, the control for the extended-feature runs: SAC frozen + extended feature on an
# untrained encoder (pretrained 1 step at lr 1e-12: its random init), ObjectPush seed 0, 40k.
EXP=/work/exp2  # this session's snapshot
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
pt $P/pre_untrained $L/l_pre.log --config pretrain/default.yaml --data $P/dataset --max-steps 1 --lr 1e-12 --batch-size 64 --features-dim 64 --hidden-dim 256 --val-every 1 --ckpt-every 1 --seed 0 --threads 1
ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile_and_feature__untrained-encoder__s0 $L/l_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pre_untrained/encoder.pt --obs-mode visuotactile_and_feature --variant "untrained encoder" --steps 40000 --eval-freq 5000 --seed 0 --threads 1
log "lane L done"
