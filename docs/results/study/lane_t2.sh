#!/usr/bin/env bash
# Lane T2 (core 1, eighth session): plain PPO and RAD-PPO from pixels on EdgeFollow to 100k env steps, seed 2;
# then plain pixel SAC (batch 64) seed 0 to 20k from scratch. Only its first run (plain PPO) ran from this script:
# lane T3 replaced it after that, with RAD-PPO seed 2 and the joint M2CURL-SAC ablation instead of plain SAC.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
for a in ppo rad_ppo; do
  ft $R/m2r-EdgeFollow-v0__${a}__scratch__visuotactile__100k__s2 $L/t2_${a}_s2.log --config rl/edge_follow_ppo.yaml --algo $a --mode scratch --seed 2 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
done
ft $R/m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64__s0 $L/t2_sac_s0.log --config rl/edge_follow_sac.yaml --algo sac --mode scratch --steps 20000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 0 --threads 1
log "lane T2 done"
