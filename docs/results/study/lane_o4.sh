#!/usr/bin/env bash
# Lane O4 (core 1, after lane O2's PID $1): the test suite of main, then seed 2 of SAC fine-tuning the default
# pretrained encoder on EdgeFollow at batch 64, to 15k env steps.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
log "tests"; (cd /work/main && unset PYTHONPATH && python -m pytest -q -p no:cacheprovider > $L/o4_tests.log 2>&1); log "tests rc=$?"
ft $R/m2r-EdgeFollow-v0__sac__finetune__visuotactile__batch-64__s2 $L/o4_ft.log --config rl/edge_follow_sac.yaml --algo sac --mode finetune --encoder $P/pretrain/encoder.pt --steps 15000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 2 --threads 1
log "lane O4 done"
