#!/usr/bin/env bash
# Installs the Debian 12 packages saltation needs to build, test and render (only what is missing).
# python3-ase: the export test reads the extended XYZ file back with ASE; clang-format:
# scripts/check-format.sh; libboost1.74-dev: Boost.Beast, the HTTP and WebSocket server of
# `saltation serve` (header-only); chromium: the browser tests of its page (headless, through the
# DevTools protocol).
set -euo pipefail
packages=(cmake ninja-build g++ pkg-config libeigen3-dev libpng-dev zlib1g-dev libosmesa6-dev libgtest-dev
          libbenchmark-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libfreetype-dev
          fonts-dejavu-core ffmpeg tmux python3-ase clang-format libboost1.74-dev
          chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
