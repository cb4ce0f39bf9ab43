#!/usr/bin/env bash
# Lane A, continued (core 0): waits for PID $1 (lane A3), then more seeds of the single-modality and
# single-kind-of-term encoders.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 "$1" 2>/dev/null; do sleep 20; done
SAC="--config rl/edge_follow_sac.yaml --algo sac --mode frozen --steps 20000 --eval-freq 5000"
for s in 1 2; do
  ft $R/m2r-EdgeFollow-v0__sac__frozen__tactile__s$s $L/a_ft.log $SAC --encoder $P/pre_tactile/encoder.pt --obs-mode tactile --seed $s
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visual__s$s $L/a_ft.log $SAC --encoder $P/pre_visual/encoder.pt --obs-mode visual --seed $s
done
ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__intra-only-encoder__s1 $L/a_ft.log $SAC --encoder $P/pre_intra/encoder.pt --variant "intra-only encoder" --seed 1
ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__inter-only-encoder__s1 $L/a_ft.log $SAC --encoder $P/pre_inter/encoder.pt --variant "inter-only encoder" --seed 1
log "lane A4 done"
