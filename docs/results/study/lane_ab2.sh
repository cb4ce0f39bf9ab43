#!/usr/bin/env bash
# Lane AB2 (core 1, fifteenth session): SurfaceFollowVert RAD-PPO seed 2 to 100k, then on EdgeFollow with target_kl
# 0.1 RAD-PPO seed 2, PPO seed 0 and PPO seed 1.
LANE=ab2; source /work/main/docs/results/study/lane_ab_common.sh
sfv rad_ppo scratch 2 1230
kl rad_ppo scratch 2 1250
kl ppo scratch 0 1300
kl ppo scratch 1 1300
log "lane AB2 done"
