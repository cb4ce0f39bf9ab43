#!/usr/bin/env bash
# Lane X2 (core 1, eleventh session): plain pixel SAC on EdgeFollow to 20k, seed 0, then seed 1 if it can
# start by 17:50 (reruns from the committed 15k configs; their 5k-15k evaluations should repeat).
source /work/main/data/results/queue/common.sh
E=$D/rl/edge_follow; L=$D/queue/logs; CE=/work/main/docs/results/rl/edge_follow
B=m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64
ft $E/${B}__s0 $L/x2_sac_s0.log --config $CE/${B}__s0/config.yaml --steps 20000
if [ "$(date +%H%M)" -lt 1750 ]; then
  ft $E/${B}__s1 $L/x2_sac_s1.log --config $CE/${B}__s1/config.yaml --steps 20000
else log "skip $B s1 (too late to finish inside the session)"; fi
log "lane X2 done"
