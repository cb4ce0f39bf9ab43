#!/usr/bin/env bash
# Lane D (core 1): PPO-state on ObjectPush, preset (300k), 3 seeds.
source /work/main/data/results/queue/common.sh
R=$D/rl/object_push; L=$D/queue/logs
for s in 0 1 2; do
  ft $R/m2r-ObjectPush-v0__ppo__scratch__state__s$s $L/d_ppo_state.log --config rl/object_push_ppo.yaml --algo ppo --obs-mode state --no-subproc --seed $s
done
log "lane D1 done"
