#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs, skipping those already present (idempotent).
# Run as root (or with sudo available). Nothing is downloaded from outside Debian's archive.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev libboost-dev
  libassimp-dev libpcl-dev
  catch2 libbenchmark-dev
  voro++-dev nlohmann-json3-dev libomp-dev libtomlplusplus-dev
  libjs-three
  gnuplot-nox chromium chromium-driver
  libnlopt-dev libnlopt-cxx-dev libopenmpi-dev openmpi-bin
  clang-14 libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: not root and no sudo: cannot install ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
