#!/usr/bin/env bash
# (Stopped at 12:17 while its SurfaceFollowVert run went on; lane U5 ran what fitted of the rest.)
# Lane U3 (core 0, after lane U1's first run, PID $1): the inter-only seed-0 run from 10k to 15k, then the SAC
# family's first pixel run on SurfaceFollowVert (M2CURL-SAC, batch 64, seed 0, 10k), then the inter-only runs on to
# 20k. (Plain pixel SAC to 20k, planned here, did not fit: updates ran at ~3.4/s, not 4.)
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; S=$D/rl/surface_follow_vert; L=$D/queue/logs
A=$R/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane U1's run ($1) ended"
ext $A-inter-only__s0 $L/u3_inter.log 15000
SFV=(--config rl/surface_follow_vert_sac.yaml --steps 10000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --threads 1)
ft $S/m2r-SurfaceFollowVert-v0__m2curl_sac__joint__visuotactile__batch-64__s0 $L/u3_sfv_m2curl.log "${SFV[@]}" --algo m2curl_sac --seed 0
ext $A-inter-only__s0 $L/u3_inter.log 20000
until python -c "import json,sys;s=json.load(open(sys.argv[1]));sys.exit(not(s['state']=='done' and s['timesteps']>=15000))" \
  "$A-inter-only__s1/status.json"; do
  sleep 30  # lane U4 takes the seed-1 run to 15k first
done
ext $A-inter-only__s1 $L/u3_inter.log 20000
log "lane U3 done"
