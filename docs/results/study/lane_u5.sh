#!/usr/bin/env bash
# Lane U5 (core 0, after lane U3's SurfaceFollowVert M2CURL-SAC run, PID $1; U3 stopped at 12:17 so that its last
# run, which no longer fitted the session, never started): the inter-only seed-0 run from 15k to 20k.
source /work/main/data/results/queue/common.sh
A=$D/rl/edge_follow/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane U3's run ($1) ended"
ext $A-inter-only__s0 $L/u5_inter.log 20000
log "lane U5 done"
