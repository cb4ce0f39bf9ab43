#!/usr/bin/env bash
# Lane Q1 (core 0; replaces lanes P1 and P4, which did not fit the session): plain SAC seed 1 (lane P1's run,
# PID $1, started for 20k) stopped at its 15k checkpoint and closed there; seeds 1 of M2CURL-SAC and RAD-SAC
# continued from 15k to 20k; then plain PPO from pixels on EdgeFollow to 100k env steps, seed 0.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
run=$R/m2r-EdgeFollow-v0__sac__scratch__visuotactile__batch-64__s1
at() { python -c "import json,sys;print(json.load(open(sys.argv[1]))['timesteps'])" "$1/status.json"; }
while kill -0 $1 2>/dev/null && [ "$(at $run)" -lt 15000 ]; do sleep 10; done
kill $1 2>/dev/null; while kill -0 $1 2>/dev/null; do sleep 1; done
log "stopped $run at $(at $run); closing it at 15k"
m2r finetune --out $run --resume --steps 15000 >>$L/q1_continue.log 2>&1; log "end rc=$?"
for name in m2curl_sac__joint__visuotactile__batch-64__s1 rad_sac__scratch__visuotactile__batch-64__s1; do
  log "continue $name to 20k"
  m2r finetune --out $R/m2r-EdgeFollow-v0__$name --resume --steps 20000 >>$L/q1_continue.log 2>&1
  log "end $name rc=$?"
done
ft $R/m2r-EdgeFollow-v0__ppo__scratch__visuotactile__100k__s0 $L/q1_ppo.log --config rl/edge_follow_ppo.yaml --algo ppo --mode scratch --seed 0 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
log "lane Q1 done"
