#!/usr/bin/env bash
# 2k M2CURL pretraining steps on 60 noisy-expert EdgeFollow episodes (expert noise 0.3, 10.8k frames).
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; L=$D/queue/logs
pt $P/pre_big2k $L/big_pre.log --data $P/dataset_big_expert --config pretrain/default.yaml --batch-size 64 --features-dim 64 --hidden-dim 256 --val-every 500 --ckpt-every 500 --seed 0 --threads 1 --max-steps 2000
