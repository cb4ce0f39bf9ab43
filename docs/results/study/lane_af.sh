#!/usr/bin/env bash
# Lane AF (sixteenth session): the PPO family with --target-kl 0.02 to 100k. One worker per core (the argument, 0 or
# 1); both walk the same job list in order and each job goes to the first worker that claims it (mkdir is atomic).
# First M2CURL-PPO's third EdgeFollow seed, then ObjectPush (seed by seed, every method), then PPO-state there with
# the same cap, then SurfaceFollowVert. The last field of a job is the latest start (HHMM) of this session's clock;
# 50-episode evaluations only before EVAL_BY.
LANE=af$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1320
jobs=(
  "edge_follow EdgeFollow m2curl_ppo joint 2 1300"
  "object_push ObjectPush ppo scratch 0 1245"
  "object_push ObjectPush m2curl_ppo joint 0 1230"
  "object_push ObjectPush rad_ppo scratch 0 1245"
  "object_push ObjectPush ppo scratch 1 1245"
  "object_push ObjectPush m2curl_ppo joint 1 1230"
  "object_push ObjectPush rad_ppo scratch 1 1245"
  "object_push ObjectPush ppo scratch 2 1245"
  "object_push ObjectPush m2curl_ppo joint 2 1230"
  "object_push ObjectPush rad_ppo scratch 2 1245"
  "object_push ObjectPush ppo scratch 0 1300 state"
  "object_push ObjectPush ppo scratch 1 1300 state"
  "object_push ObjectPush ppo scratch 2 1300 state"
  "surface_follow_vert SurfaceFollowVert ppo scratch 0 1250"
  "surface_follow_vert SurfaceFollowVert rad_ppo scratch 0 1250"
  "surface_follow_vert SurfaceFollowVert m2curl_ppo joint 0 1240"
)
claim_jobs "$L/af_claims" "${jobs[@]}"
log "lane AF $1 done"
