#!/usr/bin/env bash
# Lane AC (fifteenth session, after lanes AB1-AB6): plain PPO on EdgeFollow to 100k with a tighter KL cap,
# --target-kl 0.02, seeds given as arguments (seed 2 collapsed at 90k with 0.1); each starts only before 13:35,
# its 50 episodes only before 13:55.
LANE=ac$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1355
for s in "$@"; do
  r=$D/rl/edge_follow/m2r-EdgeFollow-v0__ppo__scratch__visuotactile__100k-target-kl-0.02__s$s
  if [ "$(date +%H%M)" -ge 1335 ]; then log "no time for ppo s$s target-kl 0.02"; continue; fi
  ft $r $L/${LANE}_ft.log --config rl/edge_follow_ppo.yaml --algo ppo --seed $s --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl 0.02 --variant 100k-target-kl-0.02
  if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt $EVAL_BY ]; then ev $r $L/${LANE}_eval.log; fi
done
log "lane AC $* done"
