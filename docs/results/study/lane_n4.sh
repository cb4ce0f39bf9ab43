#!/usr/bin/env bash
# Lane N4 (core 1, after lane N2's PID $1): the test suite of /work/main, then seeds 1 and 2 of SAC on the
# frozen default encoder at batch 64 on EdgeFollow.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
log "tests"; (cd /work/main && unset PYTHONPATH && timeout 1500 python -m pytest -q -p no:cacheprovider > $L/n4_tests.log 2>&1); log "tests rc=$?"
for s in 1 2; do
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__batch-64__s$s $L/n4_ft.log --config rl/edge_follow_sac.yaml --algo sac --mode frozen --encoder $P/pretrain/encoder.pt --steps 20000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed $s --threads 1
done
log "lane N4 done"
