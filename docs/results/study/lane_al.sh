#!/usr/bin/env bash
# Lane AL (eighteenth session): after lane AK's worker on the same core, SurfaceFollowVert's seeds 1 and 2 of the
# PPO family with the fixed cap, seed by seed. Time guards from lane AK's SurfaceFollowVert runs (M2CURL-PPO 27 min
# with the cap, not the 55 of ObjectPush); restarted at 17:34, before any job, with these guards. Same job format
# as lane AK.
LANE=al$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1900
while pgrep -f "lane_ak.sh $1" >/dev/null; do sleep 20; done
jobs=(
  "surface_follow_vert SurfaceFollowVert m2curl_ppo joint 1 1820 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert rad_ppo scratch 1 1830 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert ppo scratch 1 1832 visuotactile"
  "surface_follow_vert SurfaceFollowVert m2curl_ppo joint 2 1820 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert rad_ppo scratch 2 1830 visuotactile -rollout-kl"
  "surface_follow_vert SurfaceFollowVert ppo scratch 2 1832 visuotactile"
)
claim_jobs "$L/al_claims" "${jobs[@]}"
log "lane AL $1 done"
