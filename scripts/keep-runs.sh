#!/usr/bin/env bash
# Keeps the compact record of a sweep's finished runs: run.json and summary.json of each run (a
# few kB; they hold the lifetime and live flux, so `saltation merge` needs nothing else) and the
# merged results.csv, in DEST (e.g. docs/reproduction/<plan>/). Copying DEST/runs back into a
# sweep folder lets `saltation sweep` resume there without repeating those runs.
#   scripts/keep-runs.sh SWEEP_DIR DEST
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 SWEEP_DIR DEST" >&2; exit 2; }
src=$1 dest=$2
[ -d "$src/runs" ] || { echo "keep-runs: $src has no runs/ folder" >&2; exit 2; }
exe="${SALTATION:-$(dirname "$0")/../build/saltation}"
"$exe" merge "$src" --no-figures -q      # records each run's lifetime in its run.json
mkdir -p "$dest"
kept=0
while IFS= read -r -d '' summary; do
  run=$(dirname "$summary")
  case "$run" in *.tmp-*) continue ;; esac
  [ -f "$run/run.json" ] || continue
  rel=${run#"$src"/}
  mkdir -p "$dest/$rel"
  cp "$run/run.json" "$run/summary.json" "$dest/$rel/"
  kept=$((kept + 1))
done < <(find "$src/runs" -name summary.json -print0)
cp "$src/results.csv" "$dest/results.csv"
for f in sweep.json plan.toml; do [ -f "$src/$f" ] && cp "$src/$f" "$dest/"; done
echo "keep-runs: $kept runs of $src -> $dest"
