#!/usr/bin/env bash
# Lane I1 (core 1): the first session's aborted M2CURL-PPO EdgeFollow run, seed 0, to 100k (issue 13's >= 100k PPO row).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
ft $R/m2r-EdgeFollow-v0__m2curl_ppo__joint__visuotactile__100k__s0 $L/i1_ft.log --config rl/edge_follow_ppo.yaml --algo m2curl_ppo --seed 0 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
log "lane I1 done"
