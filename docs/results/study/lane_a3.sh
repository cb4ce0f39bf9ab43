#!/usr/bin/env bash
# Lane A, continued (core 0): waits for PID $1 (lane A's visual-only run), then the rest of seed 0,
# the larger-data encoder and more seeds of the untrained-encoder control.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
while kill -0 "$1" 2>/dev/null; do sleep 20; done
SAC="--config rl/edge_follow_sac.yaml --algo sac --mode frozen --steps 20000 --eval-freq 5000"
ft $R/m2r-EdgeFollow-v0__sac__frozen__tactile__s0 $L/a_ft.log $SAC --encoder $P/pre_tactile/encoder.pt --obs-mode tactile --seed 0
ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__random-data-encoder__s0 $L/a_ft.log $SAC --encoder $P/pre_randomdata/encoder.pt --variant "random-data encoder" --seed 0
ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__60-episode-2k-step-encoder__s0 $L/a_ft.log $SAC --encoder $P/pre_big2k/encoder.pt --variant "60-episode 2k-step encoder" --seed 0
for s in 1 2; do
  ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__untrained-encoder__s$s $L/a_ft.log $SAC --encoder $P/pre_untrained/encoder.pt --variant "untrained encoder" --seed $s
done
log "lane A3 done"
