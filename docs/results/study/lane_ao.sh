#!/usr/bin/env bash
# Lane AO (twentieth session, worker $1 on core $1): worker 0 first takes ObjectPush's capped RAD-PPO seed 0 from
# 270k to 500k (lane AN's run, stopped with the nineteenth session); then both workers share the seeds 1 and 2 of the
# frozen-encoder ablation's two one-seed encoder rows (the encoders re-made by the first session's commands, as in
# lane Y3): "60-episode 2k-step encoder" (60 noisy-expert episodes) and "2k-step encoder" (the 12 expert episodes).
# Time guards are epoch seconds, since this session runs past midnight. (Its first start, 22:00, found no
# $P and so claimed nothing; both workers were stopped, RAD-PPO's python left running, and the lane restarted as
# worker 1 alone, lane AQ taking core 0 after RAD-PPO.)
LANE=ao$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2359
P=$D/pretrain/edge_follow; R=$D/rl/edge_follow; mkdir -p $P
PRE="--config pretrain/default.yaml --batch-size 64 --features-dim 64 --hidden-dim 256 --seed 0 --threads 1"
SAC="--config rl/edge_follow_sac.yaml --algo sac --mode frozen --steps 20000 --eval-freq 5000"
LAST_PRE=$(date -d '2026-12-22 00:05' +%s); LAST_SAC=$(date -d '2026-12-22 00:30' +%s)
before() { [ "$(date +%s)" -lt "$1" ]; }
# recipe DATASET COLLECT_ARGS PRETRAIN_DIR VARIANT SEED: collect and pretrain unless done (the other worker may be at
# it: wait until it has finished), then SAC on the frozen encoder.
recipe() {
  local data=$P/$1 pre=$P/$3 lock=$P/$3.claimed
  if mkdir "$lock" 2>/dev/null; then
    [ -f $data/config.yaml ] || { log "collect $data"; m2r collect $2 --out $data --overwrite >>$L/${LANE}_collect.log 2>&1; }
    if before $LAST_PRE; then pt $pre $L/${LANE}_pre.log --data $data $PRE --val-every 500 --ckpt-every 500 --max-steps 2000
    else log "no time to pretrain $pre"; fi
    touch "$lock/finished"
  else
    while [ ! -f "$lock/finished" ] && before $LAST_SAC; do sleep 30; done
  fi
  if [ -f $pre/encoder.pt ] && before $LAST_SAC; then
    ft $R/m2r-EdgeFollow-v0__sac__frozen__visuotactile__${4// /-}__s$5 $L/${LANE}_ft.log $SAC --encoder $pre/encoder.pt --variant "$4" --seed $5
  else log "no time or no encoder for $4 s$5"; fi
}
if [ "$1" = 0 ]; then to500k rad_ppo scratch 0 2300 -rollout-kl; fi
BIG="--env m2r/EdgeFollow-v0 --policy expert --expert-noise 0.3 --episodes 60 --workers 1 --image-size 64 --seed 100"
EXPERT="--env m2r/EdgeFollow-v0 --policy expert --episodes 12 --workers 1 --image-size 64 --seed 0"
claims=$D/queue/ao_claims; mkdir -p $claims; i=0
for job in "dataset_big_expert|$BIG|pre_big2k|60-episode 2k-step encoder|1" \
           "dataset_big_expert|$BIG|pre_big2k|60-episode 2k-step encoder|2" \
           "dataset|$EXPERT|pre_2k|2k-step encoder|1" \
           "dataset|$EXPERT|pre_2k|2k-step encoder|2"; do
  if mkdir $claims/$i 2>/dev/null; then
    IFS='|' read -r data args pre variant seed <<<"$job"; log "job $i: $variant s$seed"
    recipe "$data" "$args" "$pre" "$variant" "$seed"
  fi
  i=$((i + 1))
done
log "lane AO $1 done"
