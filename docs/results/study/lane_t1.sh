#!/usr/bin/env bash
# Lane T1 (core 0, eighth session): M2CURL-PPO from pixels on EdgeFollow to 100k env steps, seeds 1 and 2
# (seed 0 alone had gone to 100k).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
for s in 1 2; do
  ft $R/m2r-EdgeFollow-v0__m2curl_ppo__joint__visuotactile__100k__s$s $L/t1_m2curl_ppo_s$s.log --config rl/edge_follow_ppo.yaml --algo m2curl_ppo --seed $s --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
done
log "lane T1 done"
