#!/usr/bin/env bash
# Lane AM (nineteenth session): ObjectPush's capped pixel PPO family past 100k, where the paper's gap opens (500k).
# Worker 0 first runs SurfaceFollowVert's last capped row (PPO seed 2), then plain PPO seed 0 to 500k; worker 1 runs
# M2CURL-PPO seed 0 to 500k (about 3 h here: it stops with the session; the next session resumes it with
# `to500k m2curl_ppo joint 0 HHMM -rollout-kl` under its own time guards).
# `to500k` (in lane_ab_common.sh) makes each 500k folder.
LANE=am$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2135
if [ "$1" = 0 ]; then
  capped surface_follow_vert SurfaceFollowVert ppo scratch 2 1945 0.02 visuotactile
  to500k ppo scratch 0 2000
else
  to500k m2curl_ppo joint 0 2000 -rollout-kl
fi
log "lane AM $1 done"
