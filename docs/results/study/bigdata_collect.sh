#!/usr/bin/env bash
# A larger, more varied pretraining set for EdgeFollow: 60 noisy-expert + 60 random episodes (24k frames),
# and 2k M2CURL pretraining steps on it.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; L=$D/queue/logs; mkdir -p $L
[ -f $P/dataset_big_expert/config.yaml ] || m2r collect --env m2r/EdgeFollow-v0 --policy expert --expert-noise 0.3 --episodes 60 --workers 1 --image-size 64 --seed 100 --out $P/dataset_big_expert --overwrite >>$L/big_collect.log 2>&1
[ -f $P/dataset_big_random/config.yaml ] || m2r collect --env m2r/EdgeFollow-v0 --policy random --episodes 60 --workers 1 --image-size 64 --seed 200 --out $P/dataset_big_random --overwrite >>$L/big_collect.log 2>&1
