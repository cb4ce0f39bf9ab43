#!/usr/bin/env bash
# Lane AQ (twentieth session, core 0): after ObjectPush's capped RAD-PPO seed 0 reaches 500k (lane AO's to500k, its
# python PID $1) and its 50 fresh episodes, capped pixel PPO and M2CURL-PPO seed 0 on ObjectPush to 100k with Tactile
# Gym 2's extended feature (TCP and goal pose) beside the images: the official code's default PPO observation on this
# task is tactile_and_feature, and with the feature frozen SAC learns ObjectPush where from the images alone it does not.
LANE=aq; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2359
while kill -0 "$1" 2>/dev/null; do sleep 20; done
ev_if_done $D/rl/object_push/m2r-ObjectPush-v0__rad_ppo__scratch__visuotactile__500k-target-kl-0.02-rollout-kl__s0
capped object_push ObjectPush ppo scratch 0 2330 0.02 visuotactile_and_feature
capped object_push ObjectPush m2curl_ppo joint 0 2350 0.02 visuotactile_and_feature -rollout-kl
log "lane AQ done"
