#!/usr/bin/env bash
# Lane W1 (core 0, tenth session, after lane V1, PID $1): the SAC family's third seed on SurfaceFollowVert
# (M2CURL-SAC, seed 2, to 10k), then plain SAC's if it can start by 16:00 and so finish inside the session.
source /work/main/data/results/queue/common.sh
S=$D/rl/surface_follow_vert; L=$D/queue/logs; CS=/work/main/docs/results/rl/surface_follow_vert
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane V1 ($1) ended"
B=m2r-SurfaceFollowVert-v0__m2curl_sac__joint__visuotactile__batch-64
ft $S/${B}__s2 $L/w1_sfv_m2curl.log --config $CS/${B}__s0/config.yaml --seed 2
B=m2r-SurfaceFollowVert-v0__sac__scratch__visuotactile__batch-64
if [ "$(date +%H%M)" -lt 1600 ]; then
  ft $S/${B}__s2 $L/w1_sfv_sac.log --config $CS/${B}__s0/config.yaml --seed 2
else log "skip $B s2 (too late to finish inside the session)"; fi
log "lane W1 done"
