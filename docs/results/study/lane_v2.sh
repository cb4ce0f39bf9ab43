#!/usr/bin/env bash
# Lane V2 (core 1, tenth session): the joint ablation's third seed on EdgeFollow (inter-only, seed 2, to 15k, the
# seed-0 run's config), then the SAC family's second seed on SurfaceFollowVert (RAD-SAC, then plain SAC if it can
# start by 15:45 and so finish inside the session).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; S=$D/rl/surface_follow_vert; L=$D/queue/logs
CE=/work/main/docs/results/rl/edge_follow; CS=/work/main/docs/results/rl/surface_follow_vert
A=m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64
ft $R/$A-inter-only__s2 $L/v2_inter.log --config $CE/$A-inter-only__s0/config.yaml --seed 2 --steps 15000
B=m2r-SurfaceFollowVert-v0__rad_sac__scratch__visuotactile__batch-64
ft $S/${B}__s1 $L/v2_sfv_rad.log --config $CS/${B}__s0/config.yaml --seed 1
B=m2r-SurfaceFollowVert-v0__sac__scratch__visuotactile__batch-64
if [ "$(date +%H%M)" -lt 1545 ]; then
  ft $S/${B}__s1 $L/v2_sfv_sac.log --config $CS/${B}__s0/config.yaml --seed 1
else log "skip $B s1 (too late to finish inside the session)"; fi
log "lane V2 done"
