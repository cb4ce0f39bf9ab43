#!/usr/bin/env bash
# Lane C (core 0): pretrain-then-fine-tune with PPO on EdgeFollow: the default encoder (12 expert
# episodes, 200 M2CURL steps, as for the frozen rows), then PPO fine-tuning it (--mode finetune), 30k, 3 seeds.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs; mkdir -p $P
PRE="--config pretrain/default.yaml --batch-size 64 --features-dim 64 --hidden-dim 256 --val-every 200 --ckpt-every 200 --seed 0 --threads 1"
[ -f $P/dataset/config.yaml ] || { log collect; m2r collect --env m2r/EdgeFollow-v0 --policy expert --episodes 12 --workers 1 --image-size 64 --seed 0 --out $P/dataset --overwrite >>$L/c_collect.log 2>&1; log collected; }
pt $P/pretrain $L/c_pre.log --data $P/dataset $PRE --max-steps 200
PPO="--config rl/edge_follow_ppo.yaml --steps 30000 --no-subproc"
for s in 0 1 2; do
  ft $R/m2r-EdgeFollow-v0__ppo__finetune__visuotactile__s$s $L/c_ft.log $PPO --algo ppo --mode finetune --encoder $P/pretrain/encoder.pt --seed $s
done
log "lane C3 done"
