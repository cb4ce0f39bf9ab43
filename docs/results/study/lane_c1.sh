#!/usr/bin/env bash
# Lane C (core 0): RAD-PPO on ObjectPush from pixels, seed 0, 30k steps: does pixel PPO learn ObjectPush?
source /work/main/data/results/queue/common.sh
R=$D/rl/object_push; L=$D/queue/logs
ft $R/m2r-ObjectPush-v0__rad_ppo__scratch__visuotactile__s0 $L/c_ft.log --config rl/object_push_ppo.yaml --steps 30000 --eval-freq 5000 --no-subproc --algo rad_ppo --seed 0
log "lane C1 done"
