#!/usr/bin/env bash
# Lane BF SEED (twenty-second session, one per core from 04:25): M2CURL-PPO on ObjectPush from pixels, with the fixed
# KL cap, to 500k for seed SEED (1 or 2), the paper's one gap on ObjectPush PPO (seed 0 is the nineteenth session's).
# As seed 0: first the 100k run of lane AH's command (this machine has no data/; its evaluations should match the
# committed 100k folder's), then to500k (a copy of that folder, resumed to 500k), then the 500k policy's 50 fresh
# episodes. A one-off lane taking the seed, so seeds 1 and 2 share one script.
LANE=bf$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=0655
r=$D/rl/object_push/m2r-ObjectPush-v0__m2curl_ppo__joint__visuotactile__100k-target-kl-0.02-rollout-kl__s$1
ft $r $L/${LANE}_ft.log --config rl/object_push_ppo.yaml --algo m2curl_ppo --mode joint --obs-mode visuotactile \
  --seed $1 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl 0.02 --variant 100k-target-kl-0.02-rollout-kl
to500k m2curl_ppo joint $1 0510 -rollout-kl
log "lane BF$1 done"
