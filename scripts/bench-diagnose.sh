#!/usr/bin/env bash
# Diagnosis on recordings with one effect concealed (docs/diagnose.md): six recordings to 10 kN on the
# small device (60 mm sample, 60 rocks, packing seeds 201-206, 15 N force noise) made with the bundled
# recordings' hidden k_v and friction (recordings/truth.toml) plus KEY = VALUE, then `ballast diagnose`
# with recordings/calib.toml's calibration; prints the screening, the verdict and the baseline's fit.
#   bash scripts/bench-diagnose.sh [KEY VALUE] [OUT]    (default: frame_stiffness_N_m 8e6)
# A mechanism key needs its switch too: e.g. KEY "crush_criterion" cannot be given here; the
# candidates' parameters that need no switch are frame_stiffness_N_m and rock_steel_friction_deg.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ballast=${BALLAST:-$root/build/bin/ballast}
key=${1:-frame_stiffness_N_m}
value=${2:-8e6}
out=${3:-$(mktemp -d)}
mkdir -p "$out"
{ cat "$root/recordings/truth.toml"; echo "$key = $value"; } > "$out/truth.toml"
for k in 1 2 3 4 5 6; do
  "$ballast" make-recording --config "$out/truth.toml" --count 60 --peak-force 10kN --seed $((200 + k)) --noise-seed $k \
    --force-noise-N 15 --samples 1500 --out "$out/fc_sample$k.csv" > /dev/null
done
sed 's/lab_10kN_sample/fc_sample/' "$root/recordings/calib.toml" > "$out/calib.toml"
"$ballast" diagnose --config "$out/calib.toml" --out "$out/dg" | grep -E '^(screen|verdict)'
python3 - "$out/dg/diagnosis.json" <<'EOT'
import json, sys
j = json.load(open(sys.argv[1]))
for p in j["baseline_parameters"]:
    print("baseline %s %.3g [%.3g, %.3g]" % (p["key"], p["best"], p["lo95"], p["hi95"]))
for ph in j["located"]["phases"]:
    print("phase %-15s p %.3g%s" % (ph["phase"], ph["p_value"], " significant" if ph["significant"] else ""))
EOT
echo "results in $out"
