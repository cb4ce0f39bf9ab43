#!/usr/bin/env bash
# Lane BA (twenty-first session): once lane AY is done, plain PPO seed 2 on tactile_and_feature (about 15 min with its
# 50 fresh episodes), the third seed of the row that learns; started only before 03:22.
LANE=ba; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=0345
while pgrep -f 'lane_ay.sh' >/dev/null; do sleep 10; done
capped object_push ObjectPush ppo scratch 2 0322 0.02 tactile_and_feature
log "lane BA done"
