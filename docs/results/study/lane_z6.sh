#!/usr/bin/env bash
# Lane Z6 (core 1, thirteenth session, after lane Z4, whose PID is $1): a first look at a KL cap on PPO's drops on
# EdgeFollow. RAD-PPO seed 2 to 100k with the official M2CURL code's target_kl 0.1, else the constant-rate 100k run's
# settings: a paired run (same seed, identical until a minibatch's KL first exceeds 0.15) against the run that fell
# to 0.59 and 0.56 at 50k and 60k; then its policy on the 50 fresh episodes.
while kill -0 "$1" 2>/dev/null; do sleep 30; done
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs; LANE=z6
run() {  # run ALGO SEED LATEST_START(HHMM)
  local r=$R/m2r-EdgeFollow-v0__$1__scratch__visuotactile__100k-target-kl-0.1__s$2
  if [ "$(date +%H%M)" -ge "$3" ]; then log "no time for $1 s$2"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/edge_follow_ppo.yaml --algo $1 --seed $2 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl 0.1 --variant 100k-target-kl-0.1
  if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt 1140 ]; then ev $r $L/${LANE}_eval.log; fi
}
run rad_ppo 2 1118
log "lane Z6 done"
