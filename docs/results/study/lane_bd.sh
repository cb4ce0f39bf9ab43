#!/usr/bin/env bash
# Lane BD (twenty-second session, core 0, 04:05): seed 2 of m2curl_ppo on tactile_and_feature to 100k, lane BC's run
# redone from the start: this session's machine is new and has no data/, so BC's model.zip at 90k is gone. Then its
# 50 fresh episodes.
LANE=bd; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=0650
capped object_push ObjectPush m2curl_ppo joint 2 0630 0.02 tactile_and_feature -rollout-kl
log "lane BD done"
