#!/usr/bin/env bash
# Lane AB1 (core 0, fifteenth session): SurfaceFollowVert PPO seed 1 to 100k, then on EdgeFollow with target_kl 0.1
# M2CURL-PPO seed 2 (~40 min) and PPO seed 2.
LANE=ab1; source /work/main/docs/results/study/lane_ab_common.sh
sfv ppo scratch 1 1230
kl m2curl_ppo joint 2 1235
kl ppo scratch 2 1300
log "lane AB1 done"
