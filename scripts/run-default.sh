#!/usr/bin/env bash
# Installs what is missing, builds, and runs the default scene (assets/scenes/onset.toml):
# frames, movie, time series, profiles and summary land in out/onset/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
"${BUILD_DIR:-build}/saltation" run assets/scenes/onset.toml --out out/onset "$@"
echo "run-default: outputs in $(pwd)/out/onset/ (frames in out/onset/frames/, movie out/onset/onset.mp4)"
