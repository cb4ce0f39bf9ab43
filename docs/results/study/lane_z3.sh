#!/usr/bin/env bash
# Lane Z3 (core 0, thirteenth session, after lane Z1, whose PID is $1): the PPO family on SurfaceFollowVert to 100k
# ran faster than planned (M2CURL-PPO ~42 min, PPO ~22 min per 100k), so seed 2: M2CURL-PPO, each policy then on
# the 50 fresh episodes (the run function of lane Z1).
while kill -0 "$1" 2>/dev/null; do sleep 30; done
source /work/main/data/results/queue/common.sh
R=$D/rl/surface_follow_vert; L=$D/queue/logs; LANE=z3
run() {
  local r=$R/m2r-SurfaceFollowVert-v0__$1__$2__visuotactile__100k__s$3
  if [ "$(date +%H%M)" -ge "$4" ]; then log "no time for $1 s$3"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/surface_follow_vert_ppo.yaml --algo $1 --seed $3 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
  if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt 1138 ]; then ev $r $L/${LANE}_eval.log; fi
}
run m2curl_ppo joint 2 1050
log "lane Z3 done"
