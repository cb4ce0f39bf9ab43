#!/usr/bin/env bash
# Lane T3 (core 1; replaces lane T2 after its first run, PID $1, plain PPO seed 2 to 100k): RAD-PPO seed 2 to
# 100k, then the paper's ablation on the joint method, on EdgeFollow at batch 64 rather than ObjectPush
# (5-6 h per run there): M2CURL-SAC with the intra-modal terms only, then the inter-modal terms only, seed 0,
# to 10k (where M2CURL-SAC led plain SAC on every seed). Plain SAC seed 0 to 20k (lane T2) did not fit.
source /work/main/data/results/queue/common.sh
R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 $1 2>/dev/null; do sleep 10; done
log "lane T2's run $1 ended"
ft $R/m2r-EdgeFollow-v0__rad_ppo__scratch__visuotactile__100k__s2 $L/t3_rad_ppo_s2.log --config rl/edge_follow_ppo.yaml --algo rad_ppo --mode scratch --seed 2 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
SAC="--config rl/edge_follow_sac.yaml --algo m2curl_sac --steps 10000 --eval-freq 5000 --batch-size 64 --seed 0 --threads 1"
ft $R/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64-intra-only__s0 $L/t3_intra.log $SAC --lambda-vt 0 --lambda-tv 0 --variant "batch 64, intra-only"
ft $R/m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64-inter-only__s0 $L/t3_inter.log $SAC --lambda-vv 0 --lambda-tt 0 --variant "batch 64, inter-only"
log "lane T3 done"
