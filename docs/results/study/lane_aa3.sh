#!/usr/bin/env bash
# Lane AA3 (core 0, fourteenth session, after lane AA1, whose PID is $1): the KL cap on the third method of the
# EdgeFollow PPO family, M2CURL-PPO seed 2 to 100k with --target-kl 0.1 (the constant-rate seed-2 run's last
# policy scored -1.91 on the 50 fresh episodes), then its policy on those episodes.
while kill -0 "$1" 2>/dev/null; do sleep 30; done
source /work/main/data/results/queue/common.sh
L=$D/queue/logs; LANE=aa3
# kl ALGO MODE SEED LATEST_START(HHMM): EdgeFollow to 100k with target_kl 0.1, then the 50 episodes if done before 12:40.
kl() {
  local r=$D/rl/edge_follow/m2r-EdgeFollow-v0__$1__$2__visuotactile__100k-target-kl-0.1__s$3
  if [ "$(date +%H%M)" -ge "$4" ]; then log "no time for $1 s$3 target-kl"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/edge_follow_ppo.yaml --algo $1 --seed $3 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl 0.1 --variant 100k-target-kl-0.1
  if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt 1240 ]; then ev $r $L/${LANE}_eval.log; fi
}
kl m2curl_ppo joint 2 1155
log "lane AA3 done"
