#!/usr/bin/env bash
# Lane BE (twenty-second session, core 1, 04:05): seed 2 of rad_ppo on tactile_and_feature to 100k, lane BB's run
# redone from the start for its 50 fresh episodes (its model.zip went with the last machine). Its eval.csv is compared
# with the one lane BB committed: the same seed and command should give the same evaluations.
LANE=be; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=0650
capped object_push ObjectPush rad_ppo scratch 2 0630 0.02 tactile_and_feature -rollout-kl
log "lane BE done"
