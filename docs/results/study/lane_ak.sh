#!/usr/bin/env bash
# Lane AK (eighteenth session): two workers, one per core, share this list (claim_jobs). First the ObjectPush
# seeds the seventeenth session left (M2CURL-PPO and PPO seed 2 with the fixed cap), then the PPO family on
# SurfaceFollowVert with the fixed cap, seed by seed (M2CURL-PPO first: it has the one late drop there uncapped).
LANE=ak$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1850
jobs=(
  "object_push ObjectPush m2curl_ppo joint 2 1730 visuotactile -rollout-kl"
  "object_push ObjectPush ppo scratch 2 1815 visuotactile"
  "surface_follow_vert SurfaceFollowVert m2curl_ppo joint 0 1745 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert rad_ppo scratch 0 1805 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert ppo scratch 0 1815 visuotactile"
  "surface_follow_vert SurfaceFollowVert m2curl_ppo joint 1 1745 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert rad_ppo scratch 1 1805 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert ppo scratch 1 1815 visuotactile"
)
claim_jobs "$L/ak_claims" "${jobs[@]}"
log "lane AK $1 done"
