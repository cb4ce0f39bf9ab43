#!/usr/bin/env bash
# Lane T4 (core 0, after lane T1, PID $1): joint M2CURL-SAC with the intra-modal terms only, seed 1, to 10k (the
# second seed of lane T3's intra-only run; lane T5 runs the inter-only seed 1).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane T1 ($1) ended"
SAC="--config rl/edge_follow_sac.yaml --algo m2curl_sac --steps 10000 --eval-freq 5000 --batch-size 64 --seed 1 --threads 1"
ft $R/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64-intra-only__s1 $L/t4_intra.log $SAC --lambda-vt 0 --lambda-tv 0 --variant "batch 64, intra-only"
log "lane T4 done"
