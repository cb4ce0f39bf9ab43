#!/usr/bin/env bash
# Lane P3 (core 1, after lane P2's PID $1): RAD-PPO on EdgeFollow to 100k env steps, seed 0 (the 100k row beside
# M2CURL-PPO's 100k seed 0).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
ft $R/m2r-EdgeFollow-v0__rad_ppo__scratch__visuotactile__100k__s0 $L/p3_ft.log --config rl/edge_follow_ppo.yaml --algo rad_ppo --seed 0 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
log "lane P3 done"
