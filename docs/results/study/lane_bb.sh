#!/usr/bin/env bash
# Lane BB (twenty-first session, core 0, 03:39): seed 2 of rad_ppo on tactile_and_feature to 100k, the rows' third
# seed, started 18 min before the session ends; its 50 fresh episodes only if done by 03:58. If the session ends
# first, the next one resumes it with `capped object_push ObjectPush rad_ppo scratch 2 HHMM 0.02 tactile_and_feature -rollout-kl`
# (ft resumes from the run's model.zip).
LANE=bb; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=0358
capped object_push ObjectPush rad_ppo scratch 2 0345 0.02 tactile_and_feature -rollout-kl
log "lane BB done"
