#!/usr/bin/env bash
# Lane AN (nineteenth session): after lane AM's worker 0 (and the test suite, run by hand on core 0), ObjectPush's
# capped RAD-PPO seed 0 to 500k (about 2.7 h here: it stops with the session; the next session resumes it with
# `to500k rad_ppo scratch 0 HHMM -rollout-kl` under its own time guards). `to500k` is in lane_ab_common.sh.
LANE=an$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2135
while pgrep -f "lane_am.sh $1" >/dev/null; do sleep 20; done
to500k rad_ppo scratch 0 2130 -rollout-kl
log "lane AN $1 done"
