#!/usr/bin/env bash
# The README's second command: install what is missing, build, run the whole test suite.
#   bash scripts/test-all.sh              the normal build (build/)
#   bash scripts/test-all.sh --sanitize   the same suite built by clang-14 with AddressSanitizer and
#                                         UndefinedBehaviorSanitizer, in build-asan/ (no benchmarks, no
#                                         fuzz coverage); any report fails its test
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
if [ "${1:-}" = "--sanitize" ]; then
  . "$root/scripts/lib/clang_build.sh"
  build=${BALLAST_ASAN_BUILD:-$root/build-asan}
  configure_clang_build "$build" OFF
  cmake --build "$build" -j "${BALLAST_JOBS:-$(nproc)}"
  cd "$build"
  # halt_on_error: the first report ends the process with a failure; leaks are reports too.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=0}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  # Open MPI's own leaks at MPI_Init are suppressed (third-party libraries only: the file says which).
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tests/sanitize/lsan.supp:print_suppressions=0}
elif [ -n "${1:-}" ]; then
  echo "test-all.sh: unknown option '$1' (expected nothing or --sanitize)" >&2
  exit 2
else
  bash "$root/scripts/build.sh"
  cd "$root/build"
fi
# BALLAST_CTEST_ARGS: more ctest options (split at spaces); BALLAST_CTEST_EXCLUDE: one regular expression
# of test names to leave out (ctest -E; it may hold spaces).
ctest --output-on-failure -j "${BALLAST_JOBS:-$(nproc)}" ${BALLAST_CTEST_ARGS:-} ${BALLAST_CTEST_EXCLUDE:+-E "$BALLAST_CTEST_EXCLUDE"}
