#!/usr/bin/env bash
# Lane AU (twentieth session, core 0): after lane AQ, capped M2CURL-PPO with the extended feature on ObjectPush,
# seed 1 and (if it starts by 00:20) seed 2, to 100k. Guards in epoch seconds, as in lane AT.
LANE=au; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2400
LAST=$(date -d '2026-12-22 00:20' +%s)
while pgrep -f "lane_aq.sh" >/dev/null; do sleep 20; done
capped object_push ObjectPush m2curl_ppo joint 1 2400 0.02 visuotactile_and_feature -rollout-kl
if [ "$(date +%s)" -lt "$LAST" ]; then capped object_push ObjectPush m2curl_ppo joint 2 2400 0.02 visuotactile_and_feature -rollout-kl
else log "no time for m2curl_ppo s2"; fi
log "lane AU done"
