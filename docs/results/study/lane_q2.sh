#!/usr/bin/env bash
# Lane Q2 (core 1; replaces lanes P2 and P3, which did not fit the session): plain SAC seed 2 (lane P2's run,
# PID $1, started for 20k) stopped at its 15k checkpoint and closed there; seeds 2 of M2CURL-SAC and RAD-SAC
# continued from 15k to 20k; then the test suite of main; then RAD-PPO on EdgeFollow to 100k env steps,
# seed 0.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
run=$R/m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64__s2
at() { python -c "import json,sys;print(json.load(open(sys.argv[1]))['timesteps'])" "$1/status.json"; }
while kill -0 $1 2>/dev/null && [ "$(at $run)" -lt 15000 ]; do sleep 10; done
kill $1 2>/dev/null; while kill -0 $1 2>/dev/null; do sleep 1; done
log "stopped $run at $(at $run); closing it at 15k"
m2r finetune --out $run --resume --steps 15000 >>$L/q2_continue.log 2>&1; log "end rc=$?"
for name in m2curl_sac__joint__visuotactile__batch-64__s2 rad_sac__scratch__visuotactile__batch-64__s2; do
  log "continue $name to 20k"
  m2r finetune --out $R/m2r-EdgeFollow-v0__$name --resume --steps 20000 >>$L/q2_continue.log 2>&1
  log "end $name rc=$?"
done
log "tests"; (cd /work/main && unset PYTHONPATH && python -m pytest -q -p no:cacheprovider > $L/q2_tests.log 2>&1); log "tests rc=$?"
ft $R/m2r-EdgeFollow-v0__rad_ppo__scratch__visuotactile__100k__s0 $L/q2_ppo.log --config rl/edge_follow_ppo.yaml --algo rad_ppo --seed 0 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
log "lane Q2 done"
