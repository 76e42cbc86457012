#!/usr/bin/env bash
# Builds the simulation core and its tests with AddressSanitizer (LeakSanitizer with it), UBSan
# and float-cast-overflow (CMake's SALTATION_SANITIZE) in build-sanitize/ (or
# $SANITIZE_BUILD_DIR) and runs their unit and physics tests: any finding fails the test it is in.
# CI runs it after the normal tests. `scripts/sanitize.sh all` builds and runs the app and render
# tests too (their quick ones: every label but slow), which takes much longer.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${SANITIZE_BUILD_DIR:-build-sanitize}"
jobs="${SANITIZE_JOBS:-$(nproc)}"
scope="${1:-core}"
case "$scope" in
  core) targets=(--target saltation_core_tests) tests=(-L 'unit|physics' -R '^core\.') ;;
  all) targets=() tests=(-LE slow) ;;
  *) echo "usage: scripts/sanitize.sh [core|all]" >&2; exit 2 ;;
esac
start=$SECONDS
# Extra configure flags from $SALTATION_CMAKE_FLAGS (CI: -DSALTATION_WERROR=ON).
# shellcheck disable=SC2086
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSALTATION_SANITIZE=ON \
  -DSALTATION_BENCH=OFF ${SALTATION_CMAKE_FLAGS:-} > /dev/null
cmake --build "$build" -j "$jobs" "${targets[@]}"
built=$SECONDS
# Leaks are errors too; the suppressions are the GL stack's own (llvmpipe, libLLVM), not ours.
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitize/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$build" "${tests[@]}" --output-on-failure -j "$jobs"
echo "sanitize: $scope built in $((built - start)) s, tested in $((SECONDS - built)) s"
