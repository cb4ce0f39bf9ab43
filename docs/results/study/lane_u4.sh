#!/usr/bin/env bash
# (Stopped at 12:17 while its SurfaceFollowVert run went on; lane U6 ran what fitted of the rest.)
# Lane U4 (core 1, after lane U2's first run, PID $1): the inter-only seed-1 run from 10k to 15k, then RAD-SAC and
# plain SAC from pixels on SurfaceFollowVert (batch 64, seed 0, 10k), then the intra-only runs on to 20k.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; S=$D/rl/surface_follow_vert; L=$D/queue/logs
A=$R/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane U2's run ($1) ended"
ext $A-inter-only__s1 $L/u4_inter.log 15000
SFV=(--config rl/surface_follow_vert_sac.yaml --steps 10000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --threads 1)
ft $S/m2r-SurfaceFollowVert-v0__rad_sac__scratch__visuotactile__batch-64__s0 $L/u4_sfv_rad.log "${SFV[@]}" --algo rad_sac --seed 0
ft $S/m2r-SurfaceFollowVert-v0__sac__scratch__visuotactile__batch-64__s0 $L/u4_sfv_sac.log "${SFV[@]}" --algo sac --mode scratch --seed 0
ext $A-intra-only__s0 $L/u4_intra.log 20000
ext $A-intra-only__s1 $L/u4_intra.log 20000
log "lane U4 done"
