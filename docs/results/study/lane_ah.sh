#!/usr/bin/env bash
# Lane AH (sixteenth session): RAD-PPO and M2CURL-PPO with --target-kl 0.02 again, on m2r after commit 095f7e1, whose
# cap reads the KL on the rollout's unshifted observations (variant 100k-target-kl-0.02-rollout-kl); before it, that
# cap left about four in five of their updates without a step (lane AF's runs of them). Runs from its own snapshot
# (EXP=/work/exp2), one worker per core (the argument), after the AF and AG workers on that core; lane AF's
# unstarted jobs and all of lane AG's were claimed by hand at 11:31 so that those lanes end after their current run.
# Same job format as lane AF, with the variant suffix last (claim_jobs in lane_ab_common.sh).
export EXP=/work/exp2
LANE=ah$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1325
while pgrep -f "lane_a[fg].sh $1" >/dev/null; do sleep 20; done
jobs=(
  "edge_follow EdgeFollow rad_ppo scratch 0 1300 visuotactile -rollout-kl"
  "edge_follow EdgeFollow m2curl_ppo joint 0 1255 visuotactile -rollout-kl"
  "edge_follow EdgeFollow rad_ppo scratch 1 1300 visuotactile -rollout-kl"
  "edge_follow EdgeFollow m2curl_ppo joint 1 1255 visuotactile -rollout-kl"
  "edge_follow EdgeFollow rad_ppo scratch 2 1300 visuotactile -rollout-kl"
  "edge_follow EdgeFollow m2curl_ppo joint 2 1255 visuotactile -rollout-kl"
  "object_push ObjectPush rad_ppo scratch 0 1245 visuotactile -rollout-kl"
  "object_push ObjectPush m2curl_ppo joint 0 1240 visuotactile -rollout-kl"
  "object_push ObjectPush ppo scratch 2 1245 visuotactile"
)
claim_jobs "$L/ah_claims" "${jobs[@]}"
log "lane AH $1 done"
