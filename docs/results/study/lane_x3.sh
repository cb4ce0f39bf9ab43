#!/usr/bin/env bash
# Lane X3 (core 0, eleventh session, after lane X1, PID $1): the nine SurfaceFollowVert SAC-family policies at 10k
# (M2CURL-SAC, RAD-SAC, plain SAC; seeds 0-2), each on the same 50 fresh episodes (`m2r eval --seed 12345`, not
# the runs' evaluation seeds), one CSV row per episode beside the run. Runs from the snapshot /work/exp2, which has
# `m2r eval --csv`.
export EXP=/work/exp2 OMP_NUM_THREADS=1
source /work/main/data/results/queue/common.sh
S=$D/rl/surface_follow_vert; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane X1 ($1) ended"
for m in m2curl_sac__joint rad_sac__scratch sac__scratch; do
  for s in 0 1 2; do ev $S/m2r-SurfaceFollowVert-v0__${m}__visuotactile__batch-64__s$s $L/x3_eval.log; done
done
log "lane X3 done"
