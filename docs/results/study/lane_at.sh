#!/usr/bin/env bash
# Lane AT (twentieth session, core 1): replaces lane AS (stopped at 23:11, 7 min into RAD-PPO seed 1's 100k -> 500k,
# its folder removed) once RAD-PPO with the extended feature had learned ObjectPush by 80k on seed 0 (lane AR): seeds 1
# and 2 of that row, then plain PPO with the feature seed 1. Guards in epoch seconds (the lane runs past midnight;
# capped's own HHMM guard is given 2400, which never stops it).
LANE=at; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2400
LAST=$(date -d '2026-12-22 00:25' +%s)
before() { [ "$(date +%s)" -lt "$1" ]; }
for s in 1 2; do
  if before $LAST; then capped object_push ObjectPush rad_ppo scratch $s 2400 0.02 visuotactile_and_feature -rollout-kl
  else log "no time for rad_ppo s$s"; fi
done
if before $LAST; then capped object_push ObjectPush ppo scratch 1 2400 0.02 visuotactile_and_feature
else log "no time for ppo s1"; fi
log "lane AT done"
