#!/usr/bin/env bash
# The README's second command: install what is missing, build, run the whole test suite.
#   bash scripts/test-all.sh              the normal build (build/)
#   bash scripts/test-all.sh --sanitize   the same suite built by clang-14 with AddressSanitizer and
#                                         UndefinedBehaviorSanitizer, in build-fuzz/ (the fuzz targets'
#                                         build: scripts/fuzz.sh --build-only); any report fails its test
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
if [ "${1:-}" = "--sanitize" ]; then
  bash "$root/scripts/fuzz.sh" --build-only
  cd "${BALLAST_FUZZ_BUILD:-$root/build-fuzz}"
  # halt_on_error: the first report ends the process with a failure; leaks are reports too.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=0}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
elif [ -n "${1:-}" ]; then
  echo "test-all.sh: unknown option '$1' (expected nothing or --sanitize)" >&2
  exit 2
else
  bash "$root/scripts/build.sh"
  cd "$root/build"
fi
ctest --output-on-failure -j "${BALLAST_JOBS:-$(nproc)}" ${BALLAST_CTEST_ARGS:-}
