#!/usr/bin/env bash
# Lane AZ (twenty-first session): once lane AX or AY is done (the first of them to finish; launched without
# taskset, so it takes the freed core), M2CURL-PPO seed 1 on tactile_and_feature, the claim list's last job, which their
# 03:05 guard skips; started only before 03:20, so it ends before the session does.
LANE=az; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=0345
while [ "$(pgrep -fc 'lane_a[xy].sh')" -ge 2 ]; do sleep 15; done
capped object_push ObjectPush m2curl_ppo joint 1 0320 0.02 tactile_and_feature -rollout-kl
log "lane AZ done"
