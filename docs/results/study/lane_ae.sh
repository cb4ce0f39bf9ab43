#!/usr/bin/env bash
# Lane AE (fifteenth session, after lane AD): M2CURL-PPO on EdgeFollow to 100k with --target-kl 0.02, one seed per
# core (the argument); starts only before 13:57, its 50 episodes only before 14:12.
LANE=ae$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1412
r=$D/rl/edge_follow/m2r-EdgeFollow-v0__m2curl_ppo__joint__visuotactile__100k-target-kl-0.02__s$1
if [ "$(date +%H%M)" -ge 1357 ]; then log "no time for m2curl_ppo s$1 target-kl 0.02"; exit 0; fi
ft $r $L/${LANE}_ft.log --config rl/edge_follow_ppo.yaml --algo m2curl_ppo --mode joint --seed $1 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl 0.02 --variant 100k-target-kl-0.02
if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt $EVAL_BY ]; then ev $r $L/${LANE}_eval.log; fi
log "lane AE $1 done"
