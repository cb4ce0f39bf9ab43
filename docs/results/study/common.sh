# Shared by the lane scripts: run m2r from the frozen snapshot ${EXP:-/work/exp}, data under /work/main/data/results.
set -u
EXP=${EXP:-/work/exp}
export PYTHONPATH=$EXP
D=/work/main/data/results
cd "$EXP"
m2r() { python -m m2r "$@"; }
log() { echo "[$(date +%H:%M:%S)] $*"; }
# ft RUN_DIR LOG ARGS...: finetune into RUN_DIR; skip when done, resume when interrupted.
ft() {
  local out=$1 logf=$2; shift 2
  local st=""
  [ -f "$out/status.json" ] && st=$(python -c "import json,sys;print(json.load(open(sys.argv[1]))['state'])" "$out/status.json")
  if [ "$st" = "done" ]; then log "skip $out (done)"; return 0; fi
  if [ -f "$out/model.zip" ]; then
    log "resume $out"; m2r finetune "$@" --out "$out" --resume >>"$logf" 2>&1
  else
    log "start $out"; m2r finetune "$@" --out "$out" --overwrite >>"$logf" 2>&1
  fi
  log "end $out rc=$?"
}
# pt OUT LOG ARGS...: pretrain into OUT unless its encoder.pt exists.
pt() {
  local out=$1 logf=$2; shift 2
  if [ -f "$out/encoder.pt" ]; then log "skip $out (encoder.pt)"; return 0; fi
  log "pretrain $out"; m2r pretrain "$@" --out "$out" --overwrite >>"$logf" 2>&1; log "end $out rc=$?"
}
# ext RUN_DIR LOG STEPS: continue a finished (or interrupted) run to STEPS env steps with its saved config.
ext() {
  local out=$1 logf=$2 steps=$3
  local t
  t=$(python -c "import json,sys;print(json.load(open(sys.argv[1]))['timesteps'])" "$out/status.json")
  if [ "$t" -ge "$steps" ]; then log "skip $out (at $t)"; return 0; fi
  log "extend $out from $t to $steps"; m2r finetune --out "$out" --resume --steps "$steps" >>"$logf" 2>&1
  log "end $out rc=$?"
}
# ev RUN_DIR LOG: play the run's model.zip on the same 50 fresh episodes as every other run (`m2r eval --seed 12345`),
# one CSV row per episode in RUN_DIR/eval_50_episodes.csv; skip when that file exists.
ev() {
  local out=$1 logf=$2
  if [ -f "$out/eval_50_episodes.csv" ]; then log "skip $out (done)"; return 0; fi
  log "eval $out"; m2r eval "$out/model.zip" --episodes 50 --seed 12345 --csv "$out/eval_50_episodes.csv" >>"$logf" 2>&1
  log "end $out rc=$?"
}
