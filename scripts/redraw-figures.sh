#!/usr/bin/env bash
# Redraws the report's figures from the committed data alone (docs/reproduction/*/results.csv,
# no run folders) into OUT (default out/reproduction), never over the committed files:
# Figs. 3a, 3b, 3c and Fig. 3c from the lifetimes per sweep, and the box-width comparisons of the
# lifetime plans (live flux, lifetimes, the finite-size verdict). Figs. 2, 4 and 5 need the runs'
# time series and profiles, which are not committed: rerun the plan for those.
#   scripts/redraw-figures.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/reproduction}"
exe="${SALTATION:-build/saltation}"
mkdir -p "$out"
for dir in docs/reproduction/*/; do
  dir=${dir%/}
  [ -f "$dir/results.csv" ] || continue
  "$exe" figures "$dir" --out "$out/$(basename "$dir")" -q
done
boxes=()
for w in 250 500 1000 2000; do
  [ -f "docs/reproduction/lifetime_w$w/results.csv" ] && boxes+=("docs/reproduction/lifetime_w$w")
done
if [ ${#boxes[@]} -ge 1 ]; then
  "$exe" compare "${boxes[@]}" --branch down --out "$out/lifetime"
fi
echo "redraw-figures: figures in $out/"
