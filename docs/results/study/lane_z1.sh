#!/usr/bin/env bash
# Lane Z1 (core 0, thirteenth session): the pixel PPO family on SurfaceFollowVert to 100k (the minimum; the
# committed runs stop at 20k), the preset's settings as on EdgeFollow's 100k runs: M2CURL-PPO seed 0, RAD-PPO seed 0,
# PPO seed 1, each policy then on the 50 fresh episodes.
source /work/main/data/results/queue/common.sh
R=$D/rl/surface_follow_vert; L=$D/queue/logs; LANE=z1
# run ALGO MODE SEED LATEST_START(HHMM): the 100k run, then its policy on the 50 episodes if done before 11:38.
run() {
  local r=$R/m2r-SurfaceFollowVert-v0__$1__$2__visuotactile__100k__s$3
  if [ "$(date +%H%M)" -ge "$4" ]; then log "no time for $1 s$3"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/surface_follow_vert_ppo.yaml --algo $1 --seed $3 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
  if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt 1138 ]; then ev $r $L/${LANE}_eval.log; fi
}
run m2curl_ppo joint 0 1000
run rad_ppo scratch 0 1050
run ppo scratch 1 1058
log "lane Z1 done"
