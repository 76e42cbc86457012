#!/usr/bin/env bash
# Configures and builds saltation (Release) in build/ (or $BUILD_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build}"
# Extra configure flags from $SALTATION_CMAKE_FLAGS (CI: -DSALTATION_WERROR=ON).
# shellcheck disable=SC2086
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release ${SALTATION_CMAKE_FLAGS:-} > /dev/null
cmake --build "$build" -j "$(nproc)"
