#!/usr/bin/env bash
# Lane AG (sixteenth session): follows lane AF on the same core (the argument, 0 or 1) once that worker ends. ObjectPush
# runs at 40-60 min per 100k here (lane AF's first, 43 steps/s), so lane AF's ObjectPush seeds 1-2 and its PPO-state
# jobs were claimed by hand before any worker reached them (mkdir of their claim folders, 10:57): ObjectPush has seed
# 0 of each pixel method, and SurfaceFollowVert gets three seeds with the cap instead. Same job format as lane AF.
LANE=ag$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1320
while pgrep -f "lane_af.sh $1" >/dev/null; do sleep 30; done
C=$L/ag_claims; mkdir -p "$C"
jobs=(
  "surface_follow_vert SurfaceFollowVert ppo scratch 1 1255"
  "surface_follow_vert SurfaceFollowVert rad_ppo scratch 1 1255"
  "surface_follow_vert SurfaceFollowVert m2curl_ppo joint 1 1245"
  "surface_follow_vert SurfaceFollowVert ppo scratch 2 1255"
  "surface_follow_vert SurfaceFollowVert rad_ppo scratch 2 1255"
  "surface_follow_vert SurfaceFollowVert m2curl_ppo joint 2 1245"
  "object_push ObjectPush ppo scratch 0 1300 state"
  "object_push ObjectPush ppo scratch 1 1300 state"
  "object_push ObjectPush ppo scratch 2 1300 state"
)
for i in "${!jobs[@]}"; do
  mkdir "$C/$i" 2>/dev/null || continue
  read -r task env algo mode seed latest obs <<<"${jobs[$i]}"
  log "job $i: ${jobs[$i]}"
  capped "$task" "$env" "$algo" "$mode" "$seed" "$latest" 0.02 "${obs:-visuotactile}"
done
log "lane AG $1 done"
