#!/usr/bin/env bash
# Lane AS (twentieth session, core 1): after lane AR, ObjectPush's capped RAD-PPO seed 1 from its 100k run to 500k
# (about 1.5 h here), the second seed of the one 500k row above doing nothing (seed 0: 0.65 on 50 fresh episodes).
# If the session ends first, the next one resumes it with `to500k rad_ppo scratch 1 HHMM -rollout-kl`.
LANE=as; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2359
while pgrep -f "lane_ar.sh" >/dev/null; do sleep 20; done
to500k rad_ppo scratch 1 2350 -rollout-kl
log "lane AS done"
