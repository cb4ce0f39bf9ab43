#!/usr/bin/env bash
# Lane AB6 (core 1, fifteenth session, after lane AB4, whose PID is $1): EdgeFollow M2CURL-PPO seed 1 with target_kl 0.1.
while kill -0 "$1" 2>/dev/null; do sleep 30; done
LANE=ab6; source /work/main/docs/results/study/lane_ab_common.sh
kl m2curl_ppo joint 1 1250
log "lane AB6 done"
