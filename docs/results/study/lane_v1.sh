#!/usr/bin/env bash
# Lane V1 (core 0, tenth session): the joint ablation's third seed on EdgeFollow (intra-only, seed 2, to 15k, the
# seed-0 run's config), then the SAC family's second seed on SurfaceFollowVert (M2CURL-SAC, seed 1, to 10k).
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; S=$D/rl/surface_follow_vert; L=$D/queue/logs
CE=/work/main/docs/results/rl/edge_follow; CS=/work/main/docs/results/rl/surface_follow_vert
A=m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64
ft $R/$A-intra-only__s2 $L/v1_intra.log --config $CE/$A-intra-only__s0/config.yaml --seed 2 --steps 15000
B=m2r-SurfaceFollowVert-v0__m2curl_sac__joint__visuotactile__batch-64
ft $S/${B}__s1 $L/v1_sfv_m2curl.log --config $CS/${B}__s0/config.yaml --seed 1
log "lane V1 done"
