#!/usr/bin/env bash
# Copy the small files of the run folders under data/results/rl (config.yaml, eval.csv, status.json and,
# where they were written, eval_episodes.csv and eval_50_episodes.csv (m2r eval --csv); never models, buffers or logs) to docs/results/rl and regenerate the report there.
set -euo pipefail
cd "$(dirname "$0")/../../.."
src=${1:-data/results/rl}
for status in $(find "$src" -name status.json); do
  run=$(dirname "$status")
  dest=docs/results/rl/${run#"$src"/}
  mkdir -p "$dest"
  cp "$run"/config.yaml "$run"/eval.csv "$run"/status.json "$dest"/
  for extra in eval_episodes.csv eval_50_episodes.csv; do
    if [ -f "$run/$extra" ]; then cp "$run/$extra" "$dest"/; fi
  done
done
m2r report docs/results/rl --out docs/results/rl --milestones 5000 10000 20000 40000 100000 240000 500000
