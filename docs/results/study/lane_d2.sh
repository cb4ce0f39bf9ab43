#!/usr/bin/env bash
# Lane D (core 1): PPO-state on ObjectPush, preset at 100k steps (seed 0 scored 0.90 at 30k and 1.14 at
# 60k of its planned 300k, so it was stopped and resumed to 100k), 3 seeds.
source /work/main/data/results/queue/common.sh
R=$D/rl/object_push; L=$D/queue/logs
m2r finetune --config rl/object_push_ppo.yaml --algo ppo --obs-mode state --no-subproc --seed 0 --steps 100000 --out $R/m2r-ObjectPush-v0__ppo__scratch__state__s0 --resume >>$L/d_ppo_state.log 2>&1
for s in 1 2; do
  ft $R/m2r-ObjectPush-v0__ppo__scratch__state__s$s $L/d_ppo_state.log --config rl/object_push_ppo.yaml --algo ppo --obs-mode state --no-subproc --seed $s --steps 100000
done
log "lane D2 done"
