#!/usr/bin/env bash
# Lane A (core 0): the encoder ablations on EdgeFollow, pretrain-then-frozen SAC, 20k RL steps.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs; mkdir -p $L
PRE="--config pretrain/default.yaml --batch-size 64 --features-dim 64 --hidden-dim 256 --val-every 200 --ckpt-every 200 --seed 0 --threads 1"
SAC="--config rl/edge_follow_sac.yaml --algo sac --mode frozen --steps 20000 --eval-freq 5000"
# random-policy data, same size as the expert data (12 episodes)
[ -f $P/dataset_random/config.yaml ] || { log collect random; m2r collect --env m2r/EdgeFollow-v0 --policy random --episodes 12 --workers 1 --image-size 64 --seed 0 --out $P/dataset_random --overwrite >>$L/a_collect.log 2>&1; }
pt $P/pre_untrained $L/a_pre.log --data $P/dataset $PRE --max-steps 1 --lr 1e-12
pt $P/pre_intra $L/a_pre.log --data $P/dataset $PRE --max-steps 200 --lambda-vt 0 --lambda-tv 0
pt $P/pre_inter $L/a_pre.log --data $P/dataset $PRE --max-steps 200 --lambda-vv 0 --lambda-tt 0
pt $P/pre_visual $L/a_pre.log --data $P/dataset $PRE --max-steps 200 --modalities visual
pt $P/pre_tactile $L/a_pre.log --data $P/dataset $PRE --max-steps 200 --modalities tactile
pt $P/pre_randomdata $L/a_pre.log --data $P/dataset_random $PRE --max-steps 200
pt $P/pre_2k $L/a_pre.log --data $P/dataset $PRE --max-steps 2000 --val-every 500 --ckpt-every 500
for s in 0 1 2; do
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__untrained-encoder__s$s $L/a_ft.log $SAC --encoder $P/pre_untrained/encoder.pt --variant "untrained encoder" --seed $s
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__2k-step-encoder__s$s $L/a_ft.log $SAC --encoder $P/pre_2k/encoder.pt --variant "2k-step encoder" --seed $s
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__intra-only-encoder__s$s $L/a_ft.log $SAC --encoder $P/pre_intra/encoder.pt --variant "intra-only encoder" --seed $s
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__inter-only-encoder__s$s $L/a_ft.log $SAC --encoder $P/pre_inter/encoder.pt --variant "inter-only encoder" --seed $s
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visual__s$s $L/a_ft.log $SAC --encoder $P/pre_visual/encoder.pt --obs-mode visual --seed $s
  ft $R/m2r-EdgeFollow-v0__sac__frozen__tactile__s$s $L/a_ft.log $SAC --encoder $P/pre_tactile/encoder.pt --obs-mode tactile --seed $s
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__random-data-encoder__s$s $L/a_ft.log $SAC --encoder $P/pre_randomdata/encoder.pt --variant "random-data encoder" --seed $s
done
log "lane A done"
