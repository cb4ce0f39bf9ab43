#!/usr/bin/env bash
# Lane AY (twenty-first session, core 1): ObjectPush's capped RAD-PPO seed 2 from its 100k run to 500k (about
# 1.5 h here), the missing seeds of the one 500k row that learns (seed 0: 0.65 on 50 fresh episodes). Then, sharing one
# list with the other lane (AX/AY), 100k runs with the official code's PPO observation, tactile_and_feature (the
# tactile image and the extended feature, no camera), for as long as a run can still start by 03:05.
# If the session ends first, the next one resumes the 500k run with `to500k rad_ppo scratch 2 HHMM -rollout-kl`.
LANE=ay; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=0340
to500k rad_ppo scratch 2 0135 -rollout-kl
claim_jobs $D/queue/axy_claims \
  "object_push ObjectPush ppo scratch 0 0305 tactile_and_feature" \
  "object_push ObjectPush rad_ppo scratch 0 0305 tactile_and_feature -rollout-kl" \
  "object_push ObjectPush m2curl_ppo joint 0 0305 tactile_and_feature -rollout-kl" \
  "object_push ObjectPush ppo scratch 1 0305 tactile_and_feature" \
  "object_push ObjectPush rad_ppo scratch 1 0305 tactile_and_feature -rollout-kl" \
  "object_push ObjectPush m2curl_ppo joint 1 0305 tactile_and_feature -rollout-kl"
log "lane AY done"
