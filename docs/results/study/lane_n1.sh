#!/usr/bin/env bash
# Lane N1 (core 0): M2CURL-SAC (joint) on EdgeFollow, 20k env steps at batch 64 (the paper's batch), seed 0.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
ft $R/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64__s0 $L/n1_ft.log --config rl/edge_follow_sac.yaml --algo m2curl_sac --steps 20000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 0 --threads 1
log "lane N1 done"
