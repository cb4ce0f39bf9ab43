#!/usr/bin/env bash
# Lane S2 (core 1): RAD-PPO from pixels on EdgeFollow to 100k env steps, seed 1 (is plain PPO's collapse
# at 80k on seed 0 the rule?).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
ft $R/m2r-EdgeFollow-v0__rad_ppo__scratch__visuotactile__100k__s1 $L/s2_ppo.log --config rl/edge_follow_ppo.yaml --algo rad_ppo --mode scratch --seed 1 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
log "lane S2 done"
