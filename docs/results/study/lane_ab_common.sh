# Shared by lanes AB1/AB2 (fifteenth session; the fourteenth session's lanes AA1-AA4 were cut off with their machine
# at ~11:20): sfv/kl run one 100k PPO-family run and then its policy on the 50 fresh episodes (`ev`) if the run is
# done before EVAL_BY (HHMM). Each skips a run that would start at or after its LATEST_START.
source /work/main/data/results/queue/common.sh
L=$D/queue/logs
EVAL_BY=1325
# ev_if_done RUN_DIR: the run's 50 fresh episodes (ev) if it is done and the time is before EVAL_BY.
ev_if_done() {
  if grep -q '"done"' "$1/status.json" && [ "$(date +%H%M)" -lt $EVAL_BY ]; then ev "$1" "$L/${LANE}_eval.log"; fi
}
# sfv ALGO MODE SEED LATEST_START: SurfaceFollowVert to 100k, the same command as lanes Z1-Z4 and AA1/AA2.
sfv() {
  local r=$D/rl/surface_follow_vert/m2r-SurfaceFollowVert-v0__$1__$2__visuotactile__100k__s$3
  if [ "$(date +%H%M)" -ge "$4" ]; then log "no time for $1 s$3"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/surface_follow_vert_ppo.yaml --algo $1 --seed $3 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --variant 100k
  ev_if_done $r
}
# capped TASK ENV ALGO MODE SEED LATEST_START CAP [OBS_MODE] [SUFFIX]: TASK's PPO preset (rl/TASK_ppo.yaml) on
# m2r/ENV-v0 to 100k with --target-kl CAP (variant 100k-target-kl-CAP, then SUFFIX), then its 50 fresh episodes
# (lanes AF-AH; kl below for the 0.1 lanes).
capped() {
  local obs=${8:-visuotactile} variant=100k-target-kl-$7${9:-}
  local r=$D/rl/$1/m2r-$2-v0__$3__$4__${obs}__${variant}__s$5
  if [ "$(date +%H%M)" -ge "$6" ]; then log "no time for $1 $3 $obs s$5 $variant"; return 0; fi
  ft $r $L/${LANE}_ft.log --config rl/$1_ppo.yaml --algo $3 --mode $4 --obs-mode $obs --seed $5 --steps 100000 --eval-freq 10000 --no-subproc --threads 1 --target-kl $7 --variant $variant
  ev_if_done $r
}
# kl ALGO MODE SEED LATEST_START: EdgeFollow to 100k with --target-kl 0.1 (lanes Z5, AA1-AA4, AB*). Those lanes ran
# the command without --mode and --obs-mode; the values passed here are the ones their config.yaml files record.
kl() { capped edge_follow EdgeFollow "$1" "$2" "$3" "$4" 0.1; }
# claim_each CLAIMS RUNNER JOB...: walk the jobs in order and run each one this worker claims first (mkdir
# CLAIMS/INDEX is atomic, so two workers can share one list) as `RUNNER JOB`, the job split into its words.
claim_each() {
  local claims=$1 runner=$2 i=0 job
  shift 2; mkdir -p "$claims"
  for job in "$@"; do
    if mkdir "$claims/$i" 2>/dev/null; then
      log "job $i: $job"
      # shellcheck disable=SC2086
      $runner $job
    fi
    i=$((i + 1))
  done
}
# capped_job TASK ENV ALGO MODE SEED LATEST_START [OBS_MODE] [SUFFIX]: capped with the cap 0.02 (lanes AF-AH).
capped_job() { capped "$1" "$2" "$3" "$4" "$5" "$6" 0.02 "${7:-visuotactile}" "${8:-}"; }
# claim_jobs CLAIMS JOB...: claim_each with capped_job, a job being "TASK ENV ALGO MODE SEED LATEST_START [OBS_MODE] [SUFFIX]".
claim_jobs() { local claims=$1; shift; claim_each "$claims" capped_job "$@"; }
# to500k ALGO MODE SEED LATEST_START [SUFFIX]: ObjectPush's capped 100k run (variant 100k-target-kl-0.02, then SUFFIX)
# to 500k in its own folder, then its 50 fresh episodes if it is done before EVAL_BY (lanes AM, AN). The new folder
# starts as a copy of the finished 100k one (model, VecNormalize statistics, tb and small files, not the 50-episode
# eval of the 100k policy), renamed to variant 500k-... in its config.yaml, and goes on from 100k with
# `m2r finetune --out RUN --resume --steps 500000`; the 100k folder stays as it was.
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
  ev_if_done "$new"
}
# before EPOCH: true while the time is before EPOCH (seconds since 1970), for guards across midnight, where the HHMM
# guards above break (0010 -ge 2350 is false); lanes AO and AT, written before this, define it themselves.
before() { [ "$(date +%s)" -lt "$1" ]; }
