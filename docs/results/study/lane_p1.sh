#!/usr/bin/env bash
# Lane P1 (core 0): plain SAC from pixels on EdgeFollow at batch 64, seed 1, to 20k env steps; then seed 0
# (run to 15k in the fifth session) and seeds 1 of M2CURL-SAC, RAD-SAC and fine-tuning SAC continued from 15k to 20k.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
ft $R/m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64__s1 $L/p1_sac.log --config rl/edge_follow_sac.yaml --algo sac --mode scratch --steps 20000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 1 --threads 1
for run in sac__scratch__visuotactile__batch-64__s0 m2curl_sac__joint__visuotactile__batch-64__s1 rad_sac__scratch__visuotactile__batch-64__s1 sac__finetune__visuotactile__batch-64__s1; do
  log "continue $run to 20k"
  m2r finetune --out $R/m2r-EdgeFollow-v0__$run --resume --steps 20000 >>$L/p1_continue.log 2>&1
  log "end $run rc=$?"
done
log "lane P1 done"
