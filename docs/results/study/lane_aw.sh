#!/usr/bin/env bash
# Lane AW (twentieth session, core 1): lane AV's job (plain PPO with the extended feature, seed 2) on core 1 once lane
# AT is done, since lane AU started M2CURL-PPO seed 2 at 00:19 and keeps core 0 past lane AV's 00:30 guard.
LANE=aw; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2400
while pgrep -f "lane_at.sh" >/dev/null; do sleep 10; done
capped object_push ObjectPush ppo scratch 2 2400 0.02 visuotactile_and_feature
log "lane AW done"
