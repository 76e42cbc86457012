#!/usr/bin/env bash
# How much a 30 fps movie (frames, PNGs, ffmpeg) slows the simulation: runs the default scene for
# DURATION simulated seconds with and without rendering, interleaved REPEATS times, and prints the
# wall times and the slowdown of the best pair. Usage: bench/movie_cost.sh [BUILD_DIR] [DURATION] [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${1:-build}/saltation"
duration="${2:-2}"
repeats="${3:-3}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
wall() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" "$1/summary.json"; }
best_plain=1e9 best_movie=1e9
for k in $(seq "$repeats"); do
  "$exe" run assets/scenes/onset.toml --set run.duration="$duration" --no-render --out "$tmp/plain" -q
  "$exe" run assets/scenes/onset.toml --set run.duration="$duration" --out "$tmp/movie" -q
  p=$(wall "$tmp/plain"); m=$(wall "$tmp/movie")
  echo "repeat $k: no render $p s, 30 fps frames + movie $m s"
  best_plain=$(python3 -c "print(min($best_plain, $p))"); best_movie=$(python3 -c "print(min($best_movie, $m))")
done
python3 -c "print('best: no render %.2f s, with movie %.2f s: slowdown %+.1f%%' % ($best_plain, $best_movie, 100 * ($best_movie / $best_plain - 1)))"
