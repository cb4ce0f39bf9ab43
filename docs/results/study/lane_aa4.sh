#!/usr/bin/env bash
# Lane AA4 (core 1, fourteenth session, after lane AA2, whose PID is $1): plain PPO, the method whose
# constant-rate 100k runs on EdgeFollow dropped most often (11 of 27 evaluations from 20k below 0.9), with
# --target-kl 0.1 on seeds 0 and 1 as well (lane AA1 runs seed 2), then each policy on the 50 fresh episodes.
while kill -0 "$1" 2>/dev/null; do sleep 30; done
source /work/main/data/results/queue/common.sh
L=$D/queue/logs; LANE=aa4
# kl ALGO MODE SEED LATEST_START(HHMM): EdgeFollow to 100k with target_kl 0.1, then the 50 episodes if done before 12:40.
kl() {
  local r=$D/rl/edge_follow/m2r-EdgeFollow-v0__$1__$2__visuotactile__100k-target-kl-0.1__s$3
  if [ "$(date +%H%M)" -ge "$4" ]; then log "no time for $1 s$3 target-kl"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/edge_follow_ppo.yaml --algo $1 --seed $3 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl 0.1 --variant 100k-target-kl-0.1
  if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt 1240 ]; then ev $r $L/${LANE}_eval.log; fi
}
kl ppo scratch 0 1210
kl ppo scratch 1 1210
log "lane AA4 done"
