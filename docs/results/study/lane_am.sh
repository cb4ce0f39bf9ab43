#!/usr/bin/env bash
# Lane AM (nineteenth session): ObjectPush's capped pixel PPO family past 100k, where the paper's gap opens (500k).
# Worker 0 first runs SurfaceFollowVert's last capped row (PPO seed 2), then plain PPO seed 0 to 500k; worker 1 runs
# M2CURL-PPO seed 0 to 500k (about 3.7 h here: it stops with the session and resumes with this lane in the next one).
# A 500k run starts as a copy of its finished 100k run (model, VecNormalize statistics, tb and small files, not the
# 50-episode eval of the 100k policy), renamed to variant 500k-... in its config.yaml, and goes on from 100k there with
# `m2r finetune --out RUN --resume --steps 500000`; the 100k folder stays as it was.
LANE=am$1; source /work/main/docs/results/study/lane_ab_common.sh
EVAL_BY=2135
# to500k ALGO MODE SEED LATEST_START [SUFFIX]: ObjectPush's 100k capped run to 500k in its own folder, then its 50
# fresh episodes if it is done before EVAL_BY.
to500k() {
  local run=$D/rl/object_push/m2r-ObjectPush-v0__$1__$2__visuotactile
  local src=${run}__100k-target-kl-0.02${5:-}__s$3 new=${run}__500k-target-kl-0.02${5:-}__s$3
  if [ "$(date +%H%M)" -ge "$4" ]; then log "no time for $1 s$3 to 500k"; return 0; fi
  if [ ! -d "$new" ]; then
    rm -rf "$new.tmp" && cp -a "$src" "$new.tmp" && rm -f "$new.tmp/eval_50_episodes.csv" &&
      sed -i -e "s/^variant: 100k-/variant: 500k-/" -e "s|^out: .*|out: $new|" "$new.tmp/config.yaml" &&
      mv "$new.tmp" "$new" && log "copied $src to $new"
  fi
  ext "$new" "$L/${LANE}_ft.log" 500000
  if grep -q '"done"' "$new/status.json" && [ "$(date +%H%M)" -lt $EVAL_BY ]; then ev "$new" "$L/${LANE}_eval.log"; fi
}
if [ "$1" = 0 ]; then
  capped surface_follow_vert SurfaceFollowVert ppo scratch 2 1945 0.02 visuotactile
  to500k ppo scratch 0 2000
else
  to500k m2curl_ppo joint 0 2000 -rollout-kl
fi
log "lane AM $1 done"
