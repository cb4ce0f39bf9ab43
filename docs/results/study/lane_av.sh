#!/usr/bin/env bash
# Lane AV (twentieth session, core 0): after lane AU, capped plain PPO with the extended feature on ObjectPush seed 2
# to 100k if it starts by 00:30 (about 20 min with its 50 fresh episodes), the third seed of that row.
LANE=av; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2400
LAST=$(date -d '2026-12-22 00:30' +%s)
while pgrep -f "lane_au.sh" >/dev/null; do sleep 20; done
if [ "$(date +%s)" -lt "$LAST" ]; then capped object_push ObjectPush ppo scratch 2 2400 0.02 visuotactile_and_feature
else log "no time for ppo s2"; fi
log "lane AV done"
