#!/usr/bin/env bash
# Lane AI (seventeenth session): ObjectPush RAD-PPO and M2CURL-PPO with the fixed --target-kl 0.02 (variant
# 100k-target-kl-0.02-rollout-kl, m2r at commit 8fa264c), seeds 0-2, and plain PPO's seed 2 with the cap (its
# variant 100k-target-kl-0.02: the fix does not change PPO). One worker per core (the argument); both share the
# job list (claim_jobs in lane_ab_common.sh). Latest starts leave a 30-min run and its 50 episodes before 16:15.
LANE=ai$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1615
jobs=(
  "object_push ObjectPush rad_ppo scratch 0 1535 visuotactile -rollout-kl"
  "object_push ObjectPush m2curl_ppo joint 0 1530 visuotactile -rollout-kl"
  "object_push ObjectPush rad_ppo scratch 1 1535 visuotactile -rollout-kl"
  "object_push ObjectPush m2curl_ppo joint 1 1530 visuotactile -rollout-kl"
  "object_push ObjectPush ppo scratch 2 1535 visuotactile"
  "object_push ObjectPush rad_ppo scratch 2 1535 visuotactile -rollout-kl"
  "object_push ObjectPush m2curl_ppo joint 2 1530 visuotactile -rollout-kl"
  "object_push ObjectPush ppo scratch 0 1600 state"
)
claim_jobs "$L/ai_claims" "${jobs[@]}"
log "lane AI $1 done"
