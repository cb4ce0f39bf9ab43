#!/usr/bin/env bash
# Lane H1 (core 1): after the 128 px seed 0 run (PID $1), plain PPO and M2CURL-PPO on ObjectPush from pixels, seed 0, 30k.
source /work/main/data/results/queue/common.sh
R=$D/rl/object_push; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
for a in ppo m2curl_ppo; do
  m=scratch; [ $a = m2curl_ppo ] && m=joint
  ft $R/m2r-ObjectPush-v0__${a}__${m}__visuotactile__s0 $L/h_ft.log --config rl/object_push_ppo.yaml --algo $a --steps 30000 --eval-freq 5000 --no-subproc --seed 0
done
log "lane H1 done"
