#!/usr/bin/env bash
# Lane C (core 0): ObjectPush from pixels with SAC on a frozen encoder pretrained on more varied data:
# 60 noisy-expert episodes (expert noise 0.3), 2k M2CURL steps (the EdgeFollow recipe that generalised),
# then SAC on it, 60k steps, 3 seeds. Also the default recipe's data and encoder (12 expert episodes,
# 200 steps) for the record.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs; mkdir -p $P
PRE="--config pretrain/default.yaml --batch-size 64 --features-dim 64 --hidden-dim 256 --seed 0 --threads 1"
[ -f $P/dataset_big_expert/config.yaml ] || { log collect big; m2r collect --env m2r/ObjectPush-v0 --policy expert --expert-noise 0.3 --episodes 60 --workers 1 --image-size 64 --seed 100 --out $P/dataset_big_expert --overwrite >>$L/c_collect.log 2>&1; log collected; }
pt $P/pre_big2k $L/c_pre.log --data $P/dataset_big_expert $PRE --val-every 500 --ckpt-every 500 --max-steps 2000
SAC="--config rl/object_push_sac.yaml --algo sac --mode frozen --steps 60000 --eval-freq 5000"
for s in 0 1 2; do
  ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__60-episode-2k-step-encoder__s$s $L/c_ft.log $SAC --encoder $P/pre_big2k/encoder.pt --variant "60-episode 2k-step encoder" --seed $s
done
log "lane C2 done"
