#!/usr/bin/env bash
# Lane AB5 (core 0, fifteenth session, after lane AB3, whose PID is $1): EdgeFollow M2CURL-PPO seed 0 with target_kl
# 0.1 (added when the capped runs turned out about twice as fast as the uncapped ones: the cap ends epochs early).
while kill -0 "$1" 2>/dev/null; do sleep 30; done
LANE=ab5; source /work/main/docs/results/study/lane_ab_common.sh
kl m2curl_ppo joint 0 1250
log "lane AB5 done"
