#!/usr/bin/env bash
# Lane C, continued (core 0): waits for PID $1 (lane C3), then an EdgeFollow encoder pretrained on expert
# and random rollouts together (12 + 12 episodes, one dataset of two collections, 200 steps), and SAC on
# it frozen, 20k, seeds 0-2 (the other frozen rows' budget).
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 "$1" 2>/dev/null; do sleep 20; done
PRE="--config pretrain/default.yaml --batch-size 64 --features-dim 64 --hidden-dim 256 --val-every 200 --ckpt-every 200 --seed 0 --threads 1"
[ -f $P/dataset_random/config.yaml ] || { log collect random; m2r collect --env m2r/EdgeFollow-v0 --policy random --episodes 12 --workers 1 --image-size 64 --seed 0 --out $P/dataset_random --overwrite >>$L/c_collect.log 2>&1; }
pt $P/pre_mixed $L/c_pre.log --data "$P/dataset*/*.h5" $PRE --max-steps 200
SAC="--config rl/edge_follow_sac.yaml --algo sac --mode frozen --steps 20000 --eval-freq 5000"
for s in 0 1 2; do
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__expert+random-data-encoder__s$s $L/c_ft.log $SAC --encoder $P/pre_mixed/encoder.pt --variant "expert+random-data encoder" --seed $s
done
log "lane C4 done"
