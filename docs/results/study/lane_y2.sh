#!/usr/bin/env bash
# Lane Y2 (core 1, twelfth session): as lane Y1 for plain PPO and RAD-PPO (seeds 0-2 each, `--lr-schedule
# linear`, 100k), then their 100k policies, new and old, on the 50 fresh episodes.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
for m in ppo rad_ppo; do
  for s in 0 1 2; do
    if [ "$(date +%H%M)" -lt 2118 ]; then
      ft $R/m2r-EdgeFollow-v0__${m}__scratch__visuotactile__100k-linear-lr__s$s $L/y2_ft.log --config rl/edge_follow_ppo.yaml --algo $m --mode scratch --seed $s --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --lr-schedule linear --variant 100k-linear-lr
    else log "no time for $m s$s"; fi
  done
done
for m in ppo rad_ppo; do
  for v in 100k-linear-lr 100k; do
    for s in 0 1 2; do
      r=$R/m2r-EdgeFollow-v0__${m}__scratch__visuotactile__${v}__s$s
      if [ -f $r/status.json ] && grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt 2150 ]; then ev $r $L/y2_eval.log; fi
    done
  done
done
log "lane Y2 done"
