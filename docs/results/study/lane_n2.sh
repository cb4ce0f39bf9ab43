#!/usr/bin/env bash
# Lane N2 (core 1): RAD-SAC on EdgeFollow 20k at batch 64, seed 0; SAC on the frozen default encoder at batch 64
# (the matched comparison); then the ablation encoders re-made and their seeds 1, 2.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
ft $R/m2r-EdgeFollow-v0__rad_sac__scratch__visuotactile__batch-64__s0 $L/n2_ft.log --config rl/edge_follow_sac.yaml --algo rad_sac --steps 20000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 0 --threads 1
ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__batch-64__s0 $L/n2_ft.log --config rl/edge_follow_sac.yaml --algo sac --mode frozen --encoder $P/pretrain/encoder.pt --steps 20000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 0 --threads 1
PRE="--config pretrain/default.yaml --batch-size 64 --features-dim 64 --hidden-dim 256 --val-every 200 --ckpt-every 200 --seed 0 --threads 1"
pt $P/pre_intra $L/n2_pt.log --data $P/dataset $PRE --max-steps 200 --lambda-vt 0 --lambda-tv 0
pt $P/pre_inter $L/n2_pt.log --data $P/dataset $PRE --max-steps 200 --lambda-vv 0 --lambda-tt 0
for s in 1 2; do
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__intra-only-encoder__s$s $L/n2_ft.log --config rl/edge_follow_sac.yaml --algo sac --mode frozen --steps 20000 --eval-freq 5000 --encoder $P/pre_intra/encoder.pt --variant "intra-only encoder" --seed $s --threads 1
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__inter-only-encoder__s$s $L/n2_ft.log --config rl/edge_follow_sac.yaml --algo sac --mode frozen --steps 20000 --eval-freq 5000 --encoder $P/pre_inter/encoder.pt --variant "inter-only encoder" --seed $s --threads 1
done
log "lane N2 done"
