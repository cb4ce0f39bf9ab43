#!/usr/bin/env bash
# Lane AG (sixteenth session): follows lane AF on the same core (the argument, 0 or 1) once that worker ends. Written
# at 10:51, when lane AF's first ObjectPush run showed 43 steps/s (40-60 min per 100k), with lane AF's ObjectPush seeds
# 1-2 claimed by hand so that SurfaceFollowVert would get three seeds with the cap instead; those claims were released
# at 10:56 (the run reached 129 steps/s), and at 11:31 all of this lane's jobs were claimed by hand (the cap's fix,
# lane AH), so it ran none of them. Same job format as lane AF.
LANE=ag$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1320
while pgrep -f "lane_af.sh $1" >/dev/null; do sleep 30; done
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
claim_jobs "$L/ag_claims" "${jobs[@]}"
log "lane AG $1 done"
