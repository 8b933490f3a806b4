#!/usr/bin/env bash
# Configures and builds the project into build/ (executables in build/bin/). Release with debug info.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=${BALLAST_JOBS:-$(nproc)}
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=${BALLAST_BUILD_TYPE:-RelWithDebInfo} >/dev/null
cmake --build "$root/build" -j "$jobs"
