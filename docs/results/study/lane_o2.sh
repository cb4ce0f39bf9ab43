#!/usr/bin/env bash
# Lane O2 (core 1): seeds 1 and 2 of RAD-SAC on EdgeFollow at batch 64, then seed 1 of SAC fine-tuning the
# default pretrained encoder, all to 15k env steps.
source /work/main/data/results/queue/common.sh
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; L=$D/queue/logs
for s in 1 2; do
  ft $R/m2r-EdgeFollow-v0__rad_sac__scratch__visuotactile__batch-64__s$s $L/o2_ft.log --config rl/edge_follow_sac.yaml --algo rad_sac --steps 15000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed $s --threads 1
done
ft $R/m2r-EdgeFollow-v0__sac__finetune__visuotactile__batch-64__s1 $L/o2_ft.log --config rl/edge_follow_sac.yaml --algo sac --mode finetune --encoder $P/pretrain/encoder.pt --steps 15000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed 1 --threads 1
log "lane O2 done"
