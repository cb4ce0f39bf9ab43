#!/usr/bin/env bash
# Lane B (core 1): the PPO family on EdgeFollow from pixels, 30k env steps x 3 seeds (M2CURL-PPO reached
# a score of 1.05 at 10k in its first run, so 100k per run would buy nothing the budget can afford), then
# issue-12 leftovers.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs; mkdir -p $L
PPO="--config rl/edge_follow_ppo.yaml --steps 30000 --no-subproc"
ENC=$D/pretrain/edge_follow/pretrain/encoder.pt
for s in 0 1 2; do
  ft $R/m2r-EdgeFollow-v0__m2curl_ppo__joint__visuotactile__s$s $L/b_ft.log $PPO --algo m2curl_ppo --seed $s
  ft $R/m2r-EdgeFollow-v0__rad_ppo__scratch__visuotactile__s$s $L/b_ft.log $PPO --algo rad_ppo --seed $s
  ft $R/m2r-EdgeFollow-v0__ppo__scratch__visuotactile__s$s $L/b_ft.log $PPO --algo ppo --seed $s
  ft $R/m2r-EdgeFollow-v0__ppo__frozen__visuotactile__s$s $L/b_ft.log $PPO --algo ppo --mode frozen --encoder $ENC --seed $s
done
# ObjectPush from pixels, seed 0: 40k -> 60k
ft $D/rl/object_push/m2r-ObjectPush-v0__sac__frozen__visuotactile__s0 $L/b_op.log --config rl/object_push_sac.yaml --algo sac --mode frozen --encoder $D/pretrain/object_push/pretrain/encoder.pt --steps 60000 --eval-freq 5000 --seed 0
for s in 0 1 2; do
  ft $D/rl/surface_follow_vert/m2r-SurfaceFollowVert-v0__ppo__scratch__state__s$s $L/b_ppo_state.log --config rl/surface_follow_vert_ppo.yaml --algo ppo --obs-mode state --no-subproc --seed $s
done
log "lane B done"
