#!/usr/bin/env bash
# Lane P2 (core 1): plain SAC from pixels on EdgeFollow at batch 64, seed 2, to 20k env steps; then seeds 2 of
# M2CURL-SAC, RAD-SAC and fine-tuning SAC continued from 15k to 20k; then the test suite of main.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
ft $R/m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64__s2 $L/p2_sac.log --config rl/edge_follow_sac.yaml --algo sac --mode scratch --steps 20000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 2 --threads 1
for run in m2curl_sac__joint__visuotactile__batch-64__s2 rad_sac__scratch__visuotactile__batch-64__s2 sac__finetune__visuotactile__batch-64__s2; do
  log "continue $run to 20k"
  m2r finetune --out $R/m2r-EdgeFollow-v0__$run --resume --steps 20000 >>$L/p2_continue.log 2>&1
  log "end $run rc=$?"
done
log "tests"; (cd /work/main && unset PYTHONPATH && python -m pytest -q -p no:cacheprovider > $L/p2_tests.log 2>&1); log "tests rc=$?"
log "lane P2 done"
