#!/usr/bin/env bash
# Lane AA1 (core 0, fourteenth session; the thirteenth session's lanes Z1-Z6 were cut off with their machine): the
# pixel PPO family on SurfaceFollowVert to 100k, the same command as lanes Z1-Z4: M2CURL-PPO seed 2, PPO seed 1,
# then EdgeFollow PPO seed 2 with target_kl 0.1 (lane Z5's run); each policy then on the 50 fresh episodes.
source /work/main/data/results/queue/common.sh
L=$D/queue/logs; LANE=aa1
# sfv ALGO MODE SEED LATEST_START(HHMM): the 100k SurfaceFollowVert run, then the 50 episodes if done before 12:35.
sfv() {
  local r=$D/rl/surface_follow_vert/m2r-SurfaceFollowVert-v0__$1__$2__visuotactile__100k__s$3
  if [ "$(date +%H%M)" -ge "$4" ]; then log "no time for $1 s$3"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/surface_follow_vert_ppo.yaml --algo $1 --seed $3 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
  if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt 1235 ]; then ev $r $L/${LANE}_eval.log; fi
}
# kl ALGO SEED LATEST_START(HHMM): EdgeFollow to 100k with target_kl 0.1, then the 50 episodes if done before 12:35.
kl() {
  local r=$D/rl/edge_follow/m2r-EdgeFollow-v0__$1__scratch__visuotactile__100k-target-kl-0.1__s$2
  if [ "$(date +%H%M)" -ge "$3" ]; then log "no time for $1 s$2 target-kl"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/edge_follow_ppo.yaml --algo $1 --seed $2 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl 0.1 --variant 100k-target-kl-0.1
  if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt 1235 ]; then ev $r $L/${LANE}_eval.log; fi
}
sfv m2curl_ppo joint 2 1150
sfv ppo scratch 1 1210
kl ppo 2 1210
log "lane AA1 done"
