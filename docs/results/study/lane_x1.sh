#!/usr/bin/env bash
# Lane X1 (core 0, eleventh session): the joint ablation's seed 2 from 15k to 20k (intra-only, inter-only),
# then plain pixel SAC on EdgeFollow seed 2 to 20k (rerun from its committed 15k config) if it can start by 17:45.
source /work/main/data/results/queue/common.sh
E=$D/rl/edge_follow; L=$D/queue/logs; CE=/work/main/docs/results/rl/edge_follow
A=m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64
ext $E/${A}-intra-only__s2 $L/x1_intra_s2.log 20000
ext $E/${A}-inter-only__s2 $L/x1_inter_s2.log 20000
B=m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64
if [ "$(date +%H%M)" -lt 1745 ]; then
  ft $E/${B}__s2 $L/x1_sac_s2.log --config $CE/${B}__s2/config.yaml --steps 20000
else log "skip $B s2 (too late to finish inside the session)"; fi
log "lane X1 done"
