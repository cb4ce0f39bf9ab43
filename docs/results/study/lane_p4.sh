#!/usr/bin/env bash
# Lane P4 (core 0, after lane P1's PID $1): plain PPO from pixels on EdgeFollow to 100k env steps, seed 0 (does
# PPO's drift after 10k go on?).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
ft $R/m2r-EdgeFollow-v0__ppo__scratch__visuotactile__100k__s0 $L/p4_ft.log --config rl/edge_follow_ppo.yaml --algo ppo --mode scratch --seed 0 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
log "lane P4 done"
