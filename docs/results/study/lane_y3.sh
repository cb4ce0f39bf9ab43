#!/usr/bin/env bash
# Lane Y3 (core 0, twelfth session, after lane Y1, PID $1): seeds for two one- and two-seed rows of the frozen-encoder
# ablation, with encoders re-made by the first session's commands (lane_a.sh): SAC on the random-data encoder, seeds
# 1 and 2, and on the visual-only encoder, seed 2.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 "$1" 2>/dev/null; do sleep 20; done
log "lane Y1 ($1) ended"
PRE="--config pretrain/default.yaml --batch-size 64 --features-dim 64 --hidden-dim 256 --val-every 200 --ckpt-every 200 --seed 0 --threads 1"
SAC="--config rl/edge_follow_sac.yaml --algo sac --mode frozen --steps 20000 --eval-freq 5000"
[ -f $P/dataset_random/config.yaml ] || { log collect random; m2r collect --env m2r/EdgeFollow-v0 --policy random --episodes 12 --workers 1 --image-size 64 --seed 0 --out $P/dataset_random --overwrite >>$L/y3_collect.log 2>&1; }
[ -f $P/dataset/config.yaml ] || { log collect expert; m2r collect --env m2r/EdgeFollow-v0 --policy expert --episodes 12 --workers 1 --image-size 64 --seed 0 --out $P/dataset --overwrite >>$L/y3_collect.log 2>&1; }
pt $P/pre_randomdata $L/y3_pre.log --data $P/dataset_random $PRE --max-steps 200
for s in 1 2; do
  if [ "$(date +%H%M)" -lt 2140 ]; then
    ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__random-data-encoder__s$s $L/y3_ft.log $SAC --encoder $P/pre_randomdata/encoder.pt --variant "random-data encoder" --seed $s
  else log "no time for random-data s$s"; fi
done
if [ "$(date +%H%M)" -lt 2140 ]; then
  pt $P/pre_visual $L/y3_pre.log --data $P/dataset $PRE --max-steps 200 --modalities visual
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visual__s2 $L/y3_ft.log $SAC --encoder $P/pre_visual/encoder.pt --obs-mode visual --seed 2
else log "no time for visual-only s2"; fi
log "lane Y3 done"
