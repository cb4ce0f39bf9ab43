#!/usr/bin/env bash
# Lane D, continued (core 1): waits for PID $1 (lane D2), then the PPO family on SurfaceFollowVert from
# pixels (visuotactile 64 px), 20k env steps, by seed: M2CURL-PPO, RAD-PPO, PPO.
source /work/main/data/results/queue/common.sh
R=$D/rl/surface_follow_vert; L=$D/queue/logs
while kill -0 "$1" 2>/dev/null; do sleep 20; done
PPO="--config rl/surface_follow_vert_ppo.yaml --steps 20000 --eval-freq 5000 --no-subproc"
for s in 0 1 2; do
  ft $R/m2r-SurfaceFollowVert-v0__m2curl_ppo__joint__visuotactile__s$s $L/d_sfv.log $PPO --algo m2curl_ppo --seed $s
  ft $R/m2r-SurfaceFollowVert-v0__rad_ppo__scratch__visuotactile__s$s $L/d_sfv.log $PPO --algo rad_ppo --seed $s
  ft $R/m2r-SurfaceFollowVert-v0__ppo__scratch__visuotactile__s$s $L/d_sfv.log $PPO --algo ppo --seed $s
done
log "lane D3 done"
