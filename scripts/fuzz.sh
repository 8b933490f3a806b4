#!/usr/bin/env bash
# Fuzzes every reader: builds the libFuzzer targets (tests/fuzz/fuzz_*.cpp) with clang-14, AddressSanitizer
# and UndefinedBehaviorSanitizer in build-fuzz/, makes their seed corpora (tests/fuzz/seeds.sh), and runs
# each target for SECONDS (default 60), one after another; then prints executions, corpus size and
# findings per target. Exit 1 if any target found a crash, a leak, a sanitizer report, a hang (an input
# slower than 10 s) or an allocation above 2 GB; the input that did it is kept in build-fuzz/fuzz/findings/.
#
#   bash scripts/fuzz.sh [SECONDS]          all targets
#   BALLAST_FUZZ_TARGETS="stl pcd" bash scripts/fuzz.sh 600
#   bash scripts/fuzz.sh --build-only       configure build-fuzz/ and build the targets and the ballast
#                                           executable the seeds are made with (the sanitizer test suite
#                                           has its own build without coverage: scripts/test-all.sh --sanitize)
#   BALLAST_FUZZ_NO_BUILD=1 bash scripts/fuzz.sh 600   run the targets already built
#   BALLAST_FUZZ_SEED=1 bash scripts/fuzz.sh 20         libFuzzer's random seed fixed (CI: the same mutations every run)
# The corpus grows in build-fuzz/fuzz/corpus/<target>/ and is reused by later runs.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BALLAST_FUZZ_BUILD:-$root/build-fuzz}
jobs=${BALLAST_JOBS:-$(nproc)}

build_only=0
seconds=60
case "${1:-}" in
  --build-only) build_only=1 ;;
  "") ;;
  *[!0-9]*) echo "fuzz.sh: expected SECONDS (a whole number) or --build-only, got '$1'" >&2; exit 2 ;;
  *) seconds=$1 ;;
esac

. "$root/scripts/lib/clang_build.sh"
if [ -z "${BALLAST_FUZZ_NO_BUILD:-}" ]; then
  configure_clang_build "$build" ON
  cmake --build "$build" -j "$jobs" --target fuzz_targets ballast
fi
[ $build_only -eq 1 ] && exit 0

work=$build/fuzz
bash "$root/tests/fuzz/seeds.sh" "$build/bin/ballast" "$work/seeds"
mkdir -p "$work/corpus" "$work/findings" "$work/logs"
targets=()
for exe in "$work"/fuzz_*; do targets+=("$(basename "$exe" | sed 's/^fuzz_//')"); done
if [ -n "${BALLAST_FUZZ_TARGETS:-}" ]; then read -r -a targets <<< "$BALLAST_FUZZ_TARGETS"; fi

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
printf '%-12s %8s %12s %10s %8s %s\n' target seconds executions "execs/s" corpus findings
status=0
for t in "${targets[@]}"; do
  exe=$work/fuzz_$t
  [ -x "$exe" ] || { echo "fuzz.sh: no target fuzz_$t in $work" >&2; exit 2; }
  mkdir -p "$work/corpus/$t" "$work/seeds/$t"
  log=$work/logs/$t.log
  set +e
  "$exe" -max_total_time="$seconds" ${BALLAST_FUZZ_SEED:+-seed=$BALLAST_FUZZ_SEED} -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$work/findings/$t-" "$work/corpus/$t" "$work/seeds/$t" > "$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  corpus=$(find "$work/corpus/$t" -type f | wc -l)
  found=none
  if [ $rc -ne 0 ]; then
    found="FOUND (exit $rc): $(grep -m1 -E 'ERROR|runtime error|deadly|timeout|out-of-memory|leak' "$log" || echo see "$log"); input: $(ls -t "$work/findings/$t-"* 2>/dev/null | head -1)"
    status=1
  fi
  printf '%-12s %8s %12s %10s %8s %s\n' "$t" "$seconds" "${execs:-?}" "${rate:-?}" "$corpus" "$found"
done
exit $status
