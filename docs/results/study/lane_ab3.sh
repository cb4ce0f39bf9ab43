#!/usr/bin/env bash
# Lane AB3 (core 0, fifteenth session, after lane AB1, whose PID is $1): EdgeFollow RAD-PPO seed 0 with target_kl 0.1.
while kill -0 "$1" 2>/dev/null; do sleep 30; done
LANE=ab3; source /work/main/docs/results/study/lane_ab_common.sh
kl rad_ppo scratch 0 1300
log "lane AB3 done"
