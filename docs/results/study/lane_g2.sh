#!/usr/bin/env bash
# Lane G2 (core 0): PPO-state on EdgeFollow with an entropy bonus (ent_coef 0.01 against the preset's 0), 240k, seeds 2, 0, 1:
# seed 2's policy entropy collapses (entropy loss -2.5 -> +0.3 by 160k) while its return stays near doing nothing.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
for s in 2 0 1; do
  ft $R/m2r-EdgeFollow-v0__ppo__scratch__state__ent-coef-0.01__s$s $L/g_ppo_state.log --config rl/edge_follow_ppo.yaml --algo ppo --obs-mode state --no-subproc --seed $s --steps 240000 --eval-freq 20000 --ent-coef 0.01 --variant ent-coef-0.01
done
log "lane G2 done"
