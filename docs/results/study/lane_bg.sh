#!/usr/bin/env bash
# Lane BG SEED (twenty-third session, one per core from 07:15): plain PPO on ObjectPush from pixels, with the fixed
# KL cap, to 500k for seed SEED (1 or 2), so that the 500k table has 3 seeds of every pixel PPO method (seed 0 is the
# nineteenth session's lane AM). As lane BF: first the 100k run of lanes AF-AH's command (capped's, without its
# 50-episode eval, which the committed 100k folder has; its evaluations should match that folder's), then to500k (a
# copy of that folder, resumed to 500k), then the 500k policy's 50 fresh episodes.
LANE=bg$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=0955
r=$D/rl/object_push/m2r-ObjectPush-v0__ppo__scratch__visuotactile__100k-target-kl-0.02__s$1
ft $r $L/${LANE}_ft.log --config rl/object_push_ppo.yaml --algo ppo --mode scratch --obs-mode visuotactile \
  --seed $1 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl 0.02 --variant 100k-target-kl-0.02
to500k ppo scratch $1 0830
log "lane BG$1 done"
