#!/usr/bin/env bash
# Lane AB4 (core 1, fifteenth session, after lane AB2, whose PID is $1): EdgeFollow RAD-PPO seed 1 with target_kl 0.1.
while kill -0 "$1" 2>/dev/null; do sleep 30; done
LANE=ab4; source /work/main/docs/results/study/lane_ab_common.sh
kl rad_ppo scratch 1 1300
log "lane AB4 done"
