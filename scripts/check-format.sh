#!/usr/bin/env bash
# Checks that every C++ file git tracks is formatted as .clang-format says (CI runs it).
# Fix a file with: clang-format -i FILE (or, for changed lines only, git clang-format).
set -euo pipefail
cd "$(dirname "$0")/.."
bad=()
while IFS= read -r f; do
  clang-format --dry-run --Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done < <(git ls-files '*.cpp' '*.h')
if ((${#bad[@]})); then
  printf 'check-format: %d files are not formatted (clang-format -i FILE):\n' "${#bad[@]}" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "check-format: every C++ file is formatted"
