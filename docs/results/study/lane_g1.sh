#!/usr/bin/env bash
# Lane G1 (core 0): after lane F2, PPO-state on EdgeFollow seed 2 (0.22 at 240k) to 800k: does the slow seed get there?
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
while pgrep -f lane_f2.sh >/dev/null; do sleep 10; done
ft $R/m2r-EdgeFollow-v0__ppo__scratch__state__s2 $L/g_ppo_state.log --config rl/edge_follow_ppo.yaml --algo ppo --obs-mode state --no-subproc --seed 2 --steps 800000 --eval-freq 20000
log "lane G1 done"
