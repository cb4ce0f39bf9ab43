#!/usr/bin/env bash
# Lane AJ (seventeenth session): after lane AI's worker on the same core, ObjectPush PPO-state with the cap (seeds 1
# and 2, to go with lane AI's seed 0), then the PPO family on SurfaceFollowVert with the fixed cap, seed 0 of each
# (M2CURL-PPO first: it has the one late drop there uncapped), then seed 1. Same job format as lane AI.
LANE=aj$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1615
while pgrep -f "lane_ai.sh $1" >/dev/null; do sleep 20; done
jobs=(
  "object_push ObjectPush ppo scratch 1 1600 state"
  "object_push ObjectPush ppo scratch 2 1600 state"
  "surface_follow_vert SurfaceFollowVert m2curl_ppo joint 0 1525 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert rad_ppo scratch 0 1535 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert ppo scratch 0 1535 visuotactile"
  "surface_follow_vert SurfaceFollowVert m2curl_ppo joint 1 1525 visuotactile -rollout-kl"
)
claim_jobs "$L/aj_claims" "${jobs[@]}"
log "lane AJ $1 done"
