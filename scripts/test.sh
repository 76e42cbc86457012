#!/usr/bin/env bash
# Builds saltation and runs the whole test suite (unit, physics, whole-run, CLI and render tests).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j "$(nproc)"
