#!/usr/bin/env bash
# Lane AD (fifteenth session, after lane AC): RAD-PPO on EdgeFollow to 100k with --target-kl 0.02 (plain PPO with it
# held the expert's level on all 3 seeds), seeds given as arguments; each starts only before 13:50, its 50 episodes
# only before 14:03.
LANE=ad$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1403
for s in "$@"; do
  r=$D/rl/edge_follow/m2r-EdgeFollow-v0__rad_ppo__scratch__visuotactile__100k-target-kl-0.02__s$s
  if [ "$(date +%H%M)" -ge 1350 ]; then log "no time for rad_ppo s$s target-kl 0.02"; continue; fi
  ft $r $L/${LANE}_ft.log --config rl/edge_follow_ppo.yaml --algo rad_ppo --seed $s --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl 0.02 --variant 100k-target-kl-0.02
  if grep -q '"done"' $r/status.json && [ "$(date +%H%M)" -lt $EVAL_BY ]; then ev $r $L/${LANE}_eval.log; fi
done
log "lane AD $* done"
