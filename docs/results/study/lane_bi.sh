#!/usr/bin/env bash
# Lane BI N (twenty-fourth session, one per core; N = 0 or 1): lane BH (commit c41f66d) again, with this session's
# clock guards, because data/ did not outlive the twenty-third session's machine and lane BH's runs were lost with it.
# The SAC family from pixels
# on SurfaceFollowVert lacked the two pretrained-encoder rows at the batch of 64 its other pixel rows ran at
# (EdgeFollow has them). Lane 0 first makes rl-tuning.md's SurfaceFollowVert encoder again (12 expert episodes, 200
# pretraining steps: the encoder of the frozen batch-256 row); lane 1 waits for it
# (at most 15 min). Then the two lanes share the job
# list (mkdir claims): SAC fine-tuning that encoder, then SAC on it frozen, batch 64, seeds 0-2 to 10k, each with its
# 50 fresh episodes (before EVAL_BY).
LANE=bi$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=1125
P=$D/pretrain/surface_follow_vert
R=$D/rl/surface_follow_vert
if [ "$1" = 0 ]; then
  if [ ! -f $P/dataset.done ]; then
    log "collect $P/dataset"
    m2r collect --env m2r/SurfaceFollowVert-v0 --policy expert --episodes 12 --workers 1 --image-size 64 --seed 0 \
      --out $P/dataset --overwrite >>$L/${LANE}_ft.log 2>&1 && touch $P/dataset.done
  fi
  pt $P/pretrain $L/${LANE}_ft.log --config pretrain/default.yaml --data $P/dataset --max-steps 200 --batch-size 64 \
    --features-dim 64 --hidden-dim 256 --val-every 200 --ckpt-every 200 --seed 0 --threads 1
else
  for _ in $(seq 90); do [ -f $P/pretrain/encoder.pt ] && break; sleep 10; done  # at most 15 min
fi
# sac_run MODE SEED LATEST_START: SAC with MODE (finetune or frozen) on the encoder, batch 64, to 10k.
sac_run() {
  local r=$R/m2r-SurfaceFollowVert-v0__sac__$1__visuotactile__batch-64__s$2
  if [ "$(date +%H%M)" -ge "$3" ]; then log "no time for sac $1 s$2"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/surface_follow_vert_sac.yaml --algo sac --mode $1 --encoder $P/pretrain/encoder.pt \
    --steps 10000 --eval-freq 5000 --batch-size 64 --variant "batch 64" --seed $2 --threads 1
  ev_if_done $r
}
claim_each $L/bi_claims sac_run "finetune 0 1035" "finetune 1 1035" "finetune 2 1035" "frozen 0 1055" "frozen 1 1055" "frozen 2 1055"
log "lane BI$1 done"
