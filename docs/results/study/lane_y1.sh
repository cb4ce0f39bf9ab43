#!/usr/bin/env bash
# Lane Y1 (core 0, twelfth session): is PPO's loss of the expert's level after 50k its constant learning rate?
# M2CURL-PPO on EdgeFollow to 100k, seeds 0-2, the 100k runs' settings with `--lr-schedule linear` (3e-4 down
# to 0 at 100k); then the 100k policies, new and old (constant rate, those still on disk), on the 50 fresh episodes.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
for s in 0 1 2; do
  if [ "$(date +%H%M)" -lt 2058 ]; then
    ft $R/m2r-EdgeFollow-v0__m2curl_ppo__joint__visuotactile__100k-linear-lr__s$s $L/y1_ft.log --config rl/edge_follow_ppo.yaml --algo m2curl_ppo --seed $s --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --lr-schedule linear --variant 100k-linear-lr
  else log "no time for m2curl_ppo s$s"; fi
done
for v in 100k-linear-lr 100k; do
  for s in 0 1 2; do
    r=$R/m2r-EdgeFollow-v0__m2curl_ppo__joint__visuotactile__${v}__s$s
    if [ -f $r/status.json ] && grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt 2150 ]; then ev $r $L/y1_eval.log; fi
  done
done
log "lane Y1 done"
