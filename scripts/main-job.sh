#!/usr/bin/env bash
# The README's first command: install what is missing, build, and run the whole pipeline on the bundled
# data (issue 8):
#   convert   the bundled synthetic scans (scans/) into convex polyhedra, with the picture page
#   stats     their shape statistics
#   generate  a set of 200 rocks (22/32 mm, equant) whose generator settings are matched to them
#   compare   the generated set with the converted scans, statistic by statistic (report.html)
#   hummel    a Hummel test filled with the generated rocks (when this build has `ballast hummel`)
#   calibrate k_v and the rock friction fitted to the bundled demonstration recordings (recordings/,
#             made by `ballast make-recording` with a hidden answer key: a demonstration, not a proof)
#   diagnose  where the calibrated model misses the recordings and which left-out mechanism explains it
#   index     one page, out/index.html, linking every stage's report with its key figures
# Results go to out/ in the repository's top folder (override with BALLAST_OUT). Each stage prints one
# line; its whole console output is in out/logs/<stage>.log. The first failure stops the job with a
# message naming the stage and its log. Knobs: BALLAST_MATCH_EVALUATIONS (the match search's budget,
# default 120: about 30 s on the shared 2-core VM), BALLAST_HUMMEL_ARGS (extra options for `ballast hummel`),
# BALLAST_CALIBRATE=0 (skip the calibration and diagnosis stages).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out=${BALLAST_OUT:-out}
match_evaluations=${BALLAST_MATCH_EVALUATIONS:-120}

now() { echo "$EPOCHREALTIME"; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
times=()

t=$(now)
bash "$root/scripts/setup.sh"
times+=("setup $(since "$t")")
t=$(now)
bash "$root/scripts/build.sh"
times+=("build $(since "$t")")
ballast="$root/build/bin/ballast"

# This job's own outputs only: stale results of an earlier run must not reach the index.
mkdir -p "$out"
rm -rf "$out/convert" "$out/stats" "$out/generated" "$out/compare" "$out/hummel" "$out/calibrate" "$out/diagnose" \
       "$out/logs" "$out/index.html" "$out/times.txt"
mkdir -p "$out/logs"

# stage NAME SUMMARY-PATTERN COMMAND...: runs COMMAND with its output in logs/NAME.log, prints one line
# (the log's line matching SUMMARY-PATTERN, else its last line) and the time; stops the job on failure.
stage() {
  local name=$1 pattern=$2; shift 2
  local log="$out/logs/$name.log" t0 rc=0 line secs
  t0=$(now)
  "$@" >"$log" 2>&1 || rc=$?
  secs=$(since "$t0")
  if [ "$rc" -ne 0 ]; then
    echo "main job: stage '$name' failed (exit $rc) after $secs s: $(tail -n 1 "$log")" >&2
    echo "main job: command: $*" >&2
    echo "main job: its whole output: $log" >&2
    exit 1
  fi
  line=$(grep -E -m 1 -- "$pattern" "$log" || true)
  [ -n "$line" ] || line=$(grep -v '^[[:space:]]*$' "$log" | tail -n 1 || true)
  times+=("$name $secs")
  line=$(echo "$line" | sed 's/^[[:space:]]*//')
  [ "${#line}" -le 150 ] || line="${line:0:147}..."
  printf '%-9s %6s s  %s\n' "$name" "$secs" "$line"
}

stage convert '^converted ' "$ballast" convert scans --html --out "$out/convert"
stage stats '^ *wrote ' "$ballast" stats "$out/convert/shapes.shapes.json" --out "$out/stats"
stage generate '^wrote ' "$ballast" generate --count 200 --grading 22/32 --form equant --seed 1 \
  --match "$out/convert/shapes.shapes.json" --match-evaluations "$match_evaluations" --out "$out/generated"
stage compare "match targets|statistics? differ|no statistic" "$ballast" compare "$out/convert/shapes.shapes.json" \
  "$out/generated/rocks.shapes.json" --label-a "converted scans" --label-b "generated (matched)" --out "$out/compare"
if "$ballast" hummel --help >/dev/null 2>&1; then
  # shellcheck disable=SC2086  # BALLAST_HUMMEL_ARGS is a list of options
  stage hummel 'peak|break' "$ballast" hummel --shapes "$out/generated/rocks.shapes.json" --out "$out/hummel" ${BALLAST_HUMMEL_ARGS:-}
else
  printf '%-9s %6s    %s\n' hummel - "ballast hummel is not available in this build yet: stage skipped (the index shows it as not run)"
fi
# Calibration on the bundled recordings (recordings/README.md), then the diagnosis of what is left.
if [ "${BALLAST_CALIBRATE:-1}" != 0 ]; then
  stage calibrate '^misfit at the best fit' "$ballast" calibrate --config "$root/recordings/calib.toml" --out "$out/calibrate" --quiet
  # The calibration's runs are the diagnosis's baseline (replayed from its journal, not rerun).
  stage diagnose '^verdict' "$ballast" diagnose --config "$root/recordings/calib.toml" --from "$out/calibrate" \
    --out "$out/diagnose" --refits 1
else
  for name in calibrate diagnose; do
    printf '%-9s %6s    %s\n' "$name" - "BALLAST_CALIBRATE=0: stage skipped (the index shows it as not run)"
  done
fi
printf '%s\n' "${times[@]}" >"$out/times.txt"
stage index '^wrote ' "$ballast" report-index "$out" --times "$out/times.txt"

echo "times (s):"
for entry in "${times[@]}"; do
  printf '  %-9s %7s\n' "${entry%% *}" "${entry#* }"
done
printf '%s\n' "${times[@]}" | awk '{ all += $2 } $1 != "setup" && $1 != "build" { job += $2 }
  END { printf "  %-9s %7.1f   (the pipeline after the build: %.1f)\n", "total", all, job }'
echo "main job: done; the index of every stage's outputs is $(cd "$out" && pwd)/index.html"
