#!/usr/bin/env bash
# Calibration benchmark (docs/benchmarks.md): recordings made with hidden non-default k_v, f0 and
# rock friction on packing seeds the calibration does not use, then a 3-parameter calibration against
# them; prints per parameter the truth, the 95 % interval and whether it covers the truth, and the
# wall time. With TRIALS > 1 it repeats on other recording seeds and prints the coverage rate.
#   bash scripts/bench-calibrate.sh [default|small] [TRIALS] [OUT]
# default: the default device (150 mm sample, 150 rocks), recordings at 30 and 50 kN (the issue's bar);
# small:   the 60 mm sample with 60 rocks at 8 and 12 kN (minutes instead of half an hour).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ballast=${BALLAST:-$root/build/bin/ballast}
device=${1:-default}
trials=${2:-1}
out=${3:-$(mktemp -d)}
mkdir -p "$out"
case "$device" in
  default) dev=""; count=150; peaks=(30kN 50kN); peaks_N=(30000 50000) ;;
  small) dev=$'sample_height_m = 0.06\ntube_height_m = 0.4\nfill_height_m = 0.15\n'; count=60; peaks=(8kN 12kN); peaks_N=(8000 12000) ;;
  *) echo "bench-calibrate: device must be default or small, got '$device'" >&2; exit 2 ;;
esac
. "$root/scripts/lib/three_parameters.sh"
printf '[hummel]\n%srock_kv_N_m3 = %s\nf0_Pa_m = %s\nrock_friction_deg = %s\n' "$dev" $truth_kv $truth_f0 $truth_phi > "$out/truth.toml"
covered=0 total=0
for t in $(seq 1 "$trials"); do
  d="$out/trial_$t"
  mkdir -p "$d"
  for k in 0 1; do
    "$ballast" make-recording --config "$out/truth.toml" --count $count --peak-force "${peaks[$k]}" \
      --seed $((100 + 10 * t + k)) --noise-seed $((t * 2 + k)) --out "$d/rec_${peaks[$k]}.csv" > /dev/null
  done
  cat > "$d/calib.toml" <<EOT
[calibration]
rock_count = $count
pack_cache = "../packs"
[scenario]
$dev
[[recording]]
file = "rec_${peaks[0]}.csv"
peak_force_N = ${peaks_N[0]}
[[recording]]
file = "rec_${peaks[1]}.csv"
peak_force_N = ${peaks_N[1]}
EOT
  three_parameters_toml >> "$d/calib.toml"
  start=$EPOCHREALTIME
  "$ballast" calibrate --config "$d/calib.toml" --out "$d/c" --quiet > "$d/calibrate.log"
  wall=$(awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.0f", b - a }')
  python3 - "$d/c/calibration.json" $truth_kv $truth_f0 $truth_phi "$wall" "$t" <<'EOT'
import json, sys
j = json.load(open(sys.argv[1]))
truth = {"rock_kv_N_m3": float(sys.argv[2]), "f0_Pa_m": float(sys.argv[3]), "rock_friction_deg": float(sys.argv[4])}
for p in j["parameters"]:
    t = truth[p["key"]]
    ok = p["lo95"] <= t <= p["hi95"]
    print("trial %s %-18s truth %-9.4g best %-9.4g 95%% %-9.4g .. %-9.4g %s%s" % (sys.argv[6], p["key"], t, p["best"], p["lo95"], p["hi95"],
          "covered" if ok else "MISSED", "" if p["determined"] else " (undetermined)"))
print("trial %s chi2/dof %.3g, %d runs, wall %s s" % (sys.argv[6], j["chi2_per_dof"], j["runs"], sys.argv[5]))
EOT
done | tee "$out/summary.txt"
awk '/covered|MISSED/ { n++; if ($0 ~ /covered/) c++ } END { if (n) printf "coverage: %d of %d intervals hold the truth\n", c, n }' "$out/summary.txt"
echo "results in $out"
