#!/usr/bin/env bash
# Lane U6 (core 1, after lane U4's SurfaceFollowVert RAD-SAC run, PID $1; U4 stopped at 12:17, as U3): plain SAC from
# pixels on SurfaceFollowVert (batch 64, seed 0, 10k), then the intra-only seed-0 run from 15k to 20k.
source /work/main/data/results/queue/common.sh
A=$D/rl/edge_follow/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane U4's run ($1) ended"
ft $D/rl/surface_follow_vert/m2r-SurfaceFollowVert-v0__sac__scratch__visuotactile__batch-64__s0 $L/u6_sfv_sac.log \
  --config rl/surface_follow_vert_sac.yaml --steps 10000 --eval-freq 5000 --batch-size 64 --variant "batch 64" \
  --threads 1 --algo sac --mode scratch --seed 0
ext $A-intra-only__s0 $L/u6_intra.log 20000
log "lane U6 done"
