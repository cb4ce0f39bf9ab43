#!/usr/bin/env bash
# Lane O1 (core 0): seeds 1 and 2 of M2CURL-SAC (joint) on EdgeFollow at batch 64, to 15k env steps.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
for s in 1 2; do
  ft $R/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64__s$s $L/o1_ft.log --config rl/edge_follow_sac.yaml --algo m2curl_sac --steps 15000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed $s --threads 1
done
log "lane O1 done"
