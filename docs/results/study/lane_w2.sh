#!/usr/bin/env bash
# Lane W2 (core 1, tenth session, after lane V2, PID $1): the SAC family's third seed on SurfaceFollowVert
# (RAD-SAC, seed 2, to 10k) if it can start by 16:00.
source /work/main/data/results/queue/common.sh
S=$D/rl/surface_follow_vert; L=$D/queue/logs; CS=/work/main/docs/results/rl/surface_follow_vert
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane V2 ($1) ended"
B=m2r-SurfaceFollowVert-v0__rad_sac__scratch__visuotactile__batch-64
if [ "$(date +%H%M)" -lt 1600 ]; then
  ft $S/${B}__s2 $L/w2_sfv_rad.log --config $CS/${B}__s0/config.yaml --seed 2
else log "skip $B s2 (too late to finish inside the session)"; fi
log "lane W2 done"
