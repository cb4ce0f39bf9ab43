#!/usr/bin/env bash
# Lane X4 (eleventh session; one call per core, $1 = the methods of this core): the EdgeFollow 20k policies still
# on disk (the joint ablation's intra-only and inter-only runs, plain pixel SAC; seeds 0-2) on the same 50 fresh
# episodes each (`m2r eval --seed 12345`), one CSV row per episode beside the run. Snapshot /work/exp2.
export EXP=/work/exp2 OMP_NUM_THREADS=1
source /work/main/data/results/queue/common.sh
E=$D/rl/edge_follow; L=$D/queue/logs
for m in $1; do
  for s in 0 1 2; do ev $E/m2r-EdgeFollow-v0__${m}__s$s $L/x4_eval.log; done
done
log "lane X4 ($1) done"
