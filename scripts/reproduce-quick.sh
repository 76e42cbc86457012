#!/usr/bin/env bash
# The first look at the paper's experiments that fits one session of a 2-core machine (about
# 3.3 hours there): runs the quick plans, then merges, fits and compares them into the figures and
# tables that docs/reproduction.md quotes.
#
#   scripts/reproduce-quick.sh [SWEEPS] [REPORT]
#
# SWEEPS (default out/sweep) holds one folder per plan; a killed run of this script restarts
# without losing or repeating a finished run. REPORT (default out/reproduction) gets the figures,
# the CSVs behind them and the fits; docs/reproduction/ is such a folder, committed.
set -euo pipefail
cd "$(dirname "$0")/.."
sweeps="${1:-out/sweep}"
report="${2:-out/reproduction}"
exe="${SALTATION:-build/saltation}"
[ -x "$exe" ] || scripts/build.sh

plans=(quick quick_branches quick_w500 quick_w1000 quick_settling fig2 quick_e05 quick_k1e4
       quick_full_damping quick_re quick_w500_down quick_full_damping_w500)
for p in "${plans[@]}"; do
  "$exe" sweep "assets/plans/$p.toml" --out "$sweeps/$p"
done

# Figs. 3a/b with all four branches in the default box; Figs. 4 and 5 and the focus from its
# trigger runs.
"$exe" merge "$sweeps/quick" "$sweeps/quick_branches" --out "$report/onset_250"
# Fig. 3c: the settling runs (12 seeds at each of 5 theta below the onset, up to 30 s each).
"$exe" merge "$sweeps/quick_settling" --out "$report/settling"
# Fig. 2: flux series below and above the onset with perturbations at 9, 10 and 11 s.
"$exe" merge "$sweeps/fig2" --out "$report/fig2"
# The finite-size question: boxes of 250, 500 and 1000 D; and the 500 D box's onset from both
# sides (trigger, and down from saltation at theta = 0.1).
"$exe" compare "$sweeps/quick" "$sweeps/quick_w500" "$sweeps/quick_w1000" --out "$report/width"
"$exe" merge "$sweeps/quick_w500" "$sweeps/quick_w500_down" --out "$report/onset_500"
# Beyond the paper: restitution, stiffness, damping law against the default.
"$exe" compare "$sweeps/quick" "$sweeps/quick_e05" "$sweeps/quick_k1e4" \
  "$sweeps/quick_full_damping" --out "$report/sensitivity"
# The full damping law's onset in 250 and 500 D boxes.
"$exe" compare "$sweeps/quick_full_damping" "$sweeps/quick_full_damping_w500" \
  --out "$report/full_damping_width"
# Invariance at fixed theta and Re: 200 um against 400 um grains.
"$exe" compare "$sweeps/quick" "$sweeps/quick_re" --out "$report/re"

# The runs themselves stay in SWEEPS; the report keeps results.csv (a row per run, the run's
# folder in SWEEPS named) and the figures each folder is there for (docs/reproduction.md).
rm -f "$report"/onset_250/figures/fig2.* \
  "$report"/onset_500/figures/fig{2,4,5}.* \
  "$report"/settling/figures/fig{2,3a,3b}.* \
  "$report"/fig2/figures/fig3{a,b,c}.png
echo "reproduce-quick: figures and fits in $report/ (sweeps in $sweeps/)"
