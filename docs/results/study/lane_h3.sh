#!/usr/bin/env bash
# Lane H3 (ALGO given as $1, one per core): seed 1 of plain PPO / M2CURL-PPO on ObjectPush from pixels, 30k.
source /work/main/data/results/queue/common.sh
R=$D/rl/object_push; L=$D/queue/logs
a=$1; m=scratch; [ $a = m2curl_ppo ] && m=joint
ft $R/m2r-ObjectPush-v0__${a}__${m}__visuotactile__s1 $L/h3_$a.log --config rl/object_push_ppo.yaml --algo $a --steps 30000 --eval-freq 5000 --no-subproc --seed 1
log "lane H3 $a done"
