#!/usr/bin/env bash
# Lane E2 (core 1): ObjectPush from pixels at the paper's 128 px: same recipe, SAC frozen, seed 0 to 40k.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/object_push; R=$D/rl/object_push; L=$D/queue/logs
if [ ! -d $P/dataset128 ]; then
  log "collect"; m2r collect --env m2r/ObjectPush-v0 --policy expert --episodes 12 --workers 1 --image-size 128 --seed 0 --out $P/dataset128 >>$L/e2_collect.log 2>&1; log "collect rc=$?"
fi
pt $P/pretrain128 $L/e2_pre.log --config pretrain/default.yaml --data $P/dataset128 --max-steps 200 --batch-size 64 --features-dim 64 --hidden-dim 256 --val-every 200 --ckpt-every 200 --seed 0 --threads 1
for s in ${SEEDS:-0}; do
  ft $R/m2r-ObjectPush-v0__sac__frozen__visuotactile__128px__s$s $L/e2_ft.log --config rl/object_push_sac.yaml --algo sac --mode frozen --image-size 128 --encoder $P/pretrain128/encoder.pt --steps 40000 --eval-freq 5000 --seed $s --threads 1
done
log "lane E2 done"
