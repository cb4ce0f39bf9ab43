#!/usr/bin/env bash
# Lane T5 (core 1, after lane T3, PID $1): joint M2CURL-SAC with the inter-modal terms only, seed 1, to 10k (the
# second seed of lane T3's inter-only run, beside lane T4's intra-only seed 1).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane T3 ($1) ended"
SAC="--config rl/edge_follow_sac.yaml --algo m2curl_sac --steps 10000 --eval-freq 5000 --batch-size 64 --seed 1 --threads 1"
ft $R/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64-inter-only__s1 $L/t5_inter.log $SAC --lambda-vv 0 --lambda-tt 0 --variant "batch 64, inter-only"
log "lane T5 done"
