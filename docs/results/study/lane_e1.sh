#!/usr/bin/env bash
# Lane E1 (core 0): ObjectPush from pixels, default encoder recipe at 64 px, SAC frozen, 3 seeds to 60k.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
if [ ! -f $P/dataset/config.yaml ] && [ ! -d $P/dataset ]; then
  log "collect"; m2r collect --env m2r/ObjectPush-v0 --policy expert --episodes 12 --workers 1 --image-size 64 --seed 0 --out $P/dataset >>$L/e1_collect.log 2>&1; log "collect rc=$?"
fi
pt $P/pretrain $L/e1_pre.log --config pretrain/default.yaml --data $P/dataset --max-steps 200 --batch-size 64 --features-dim 64 --hidden-dim 256 --val-every 200 --ckpt-every 200 --seed 0 --threads 1
for s in 1 2 0; do
  ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__60k__s$s $L/e1_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $P/pretrain/encoder.pt --steps 60000 --eval-freq 5000 --seed $s --threads 1
done
log "lane E1 done"
