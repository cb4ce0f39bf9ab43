#!/usr/bin/env bash
# Lane AR (twentieth session, core 1): after lane AO's worker 1, capped pixel RAD-PPO seed 0 on ObjectPush to 100k with
# the extended feature beside the images, the third of lane AQ's rows.
LANE=ar; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2359
while pgrep -f "lane_ao.sh 1" >/dev/null; do sleep 20; done
capped object_push ObjectPush rad_ppo scratch 0 2350 0.02 visuotactile_and_feature -rollout-kl
log "lane AR done"
