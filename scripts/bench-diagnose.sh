#!/usr/bin/env bash
# Diagnosis on recordings with one effect concealed (docs/diagnose.md), then `ballast diagnose` with
# its defaults; prints the screening, the verdict, the baseline's fit and the wall time.
#   [DEVICE=small|default] bash scripts/bench-diagnose.sh [KEY VALUE] [OUT]   (default: frame_stiffness_N_m 8e6)
# small (default): six recordings to 10 kN on the small device (60 mm sample, 60 rocks, packing seeds
#   201-206, 15 N force noise) made with the bundled recordings' hidden k_v and friction
#   (recordings/truth.toml) plus KEY = VALUE; recordings/calib.toml's calibration (k_v, friction free).
# default: the issue's bar, a two-recording diagnosis on the default device (150 mm sample, 150 rocks):
#   recordings to 30 and 50 kN (seeds 301, 302) with bench-calibrate.sh's hidden k_v 9e10, f0 5.5e4,
#   friction 24 deg plus KEY = VALUE; k_v, f0 and friction free, as bench-calibrate.sh's default.
#   The packs are filled in OUT/packs (a rerun into OUT reuses them; the first run's wall time includes
#   filling them).
# A mechanism's parameter that needs a switch gets it from SWITCH, TOML lines added to the hidden truth
# (e.g. SWITCH='normal_law = "elastoplastic"' with KEY unloading_stiffness_ratio); the candidates'
# parameters that need none are frame_stiffness_N_m and rock_steel_friction_deg; on the default device a
# SWITCH choosing crush_criterion = "weibull" or "mohr-coulomb" drops f0 from the truth (those laws
# have their own strengths: DEVICE=default SWITCH='crush_criterion = "weibull"' ... weibull_m 2). PSD=1 (default device
# only): each recording also carries its sieve analysis after the test (make-recording --psd), whose
# sieves become features of the calibration and the diagnosis.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ballast=${BALLAST:-$root/build/bin/ballast}
device=${DEVICE:-small}
key=${1:-frame_stiffness_N_m}
value=${2:-8e6}
switch=${SWITCH:-}
psd=${PSD:-0}
case "$psd" in 0 | 1) ;; *) echo "bench-diagnose.sh: PSD must be 0 or 1, got '$psd'" >&2; exit 2 ;; esac
[ "$psd" = 0 ] || [ "$device" = default ] || { echo "bench-diagnose.sh: PSD=1 needs DEVICE=default" >&2; exit 2; }
out=${3:-$(mktemp -d)}
case "$device" in small | default) ;; *) echo "bench-diagnose.sh: DEVICE must be small or default, got '$device'" >&2; exit 2 ;; esac
mkdir -p "$out"
out=$(cd "$out" && pwd)
if [ "$device" = small ]; then
  { cat "$root/recordings/truth.toml"; [ -z "$switch" ] || printf '%s\n' "$switch"; echo "$key = $value"; } > "$out/truth.toml"
  for k in 1 2 3 4 5 6; do
    "$ballast" make-recording --config "$out/truth.toml" --count 60 --peak-force 10kN --seed $((200 + k)) --noise-seed $k \
      --force-noise-N 15 --samples 1500 --out "$out/fc_sample$k.csv" > /dev/null
  done
  sed 's/lab_10kN_sample/fc_sample/' "$root/recordings/calib.toml" > "$out/calib.toml"
else
  . "$root/scripts/lib/three_parameters.sh"
  {
    printf '[hummel]\nrock_kv_N_m3 = %s\nrock_friction_deg = %s\n' $truth_kv $truth_phi
    # f0 belongs to the seed's strength law and those built on it; "weibull" and "mohr-coulomb" have
    # their own strength parameters (docs/mechanisms.md), so a SWITCH choosing them drops it.
    case "$switch" in
      *'crush_criterion = "weibull"'* | *'crush_criterion = "mohr-coulomb"'*) ;;
      *) printf 'f0_Pa_m = %s\n' $truth_f0 ;;
    esac
    [ -z "$switch" ] || printf '%s\n' "$switch"
    printf '%s = %s\n' "$key" "$value"
  } > "$out/truth.toml"
  for k in 1 2; do
    peak=$([ $k = 1 ] && echo 30 || echo 50)
    psd_option=()
    [ "$psd" = 0 ] || psd_option=(--psd "$out/rec_${peak}kN_psd.csv")
    "$ballast" make-recording --config "$out/truth.toml" --count 150 --peak-force ${peak}kN --seed $((300 + k)) \
      --noise-seed $((300 + k)) "${psd_option[@]}" --out "$out/rec_${peak}kN.csv" > /dev/null
  done
  {
    printf '[calibration]\nrock_count = 150\npack_cache = "%s"\n' "$out/packs"
    for peak in 30 50; do
      printf '[[recording]]\nfile = "rec_%skN.csv"\npeak_force_N = %s000\n' $peak $peak
      [ "$psd" = 0 ] || printf 'psd = "rec_%skN_psd.csv"\n' $peak
    done
  } > "$out/calib.toml"
  three_parameters_toml >> "$out/calib.toml"
fi
start=$EPOCHREALTIME
"$ballast" diagnose --config "$out/calib.toml" --out "$out/dg" > "$out/diagnose.log"
wall=$(awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.0f", b - a }')
grep -E '^(screen|verdict)' "$out/diagnose.log"
python3 - "$out/dg/diagnosis.json" "$wall" <<'EOT'
import json, sys
j = json.load(open(sys.argv[1]))
for p in j["baseline_parameters"]:
    print("baseline %s %.3g [%.3g, %.3g]" % (p["key"], p["best"], p["lo95"], p["hi95"]))
for ph in j["located"]["phases"]:
    print("phase %-15s p %.3g%s" % (ph["phase"], ph["p_value"], " significant" if ph["significant"] else ""))
for r in j.get("refits", []):
    print("refit %-20s chi2 drop %.3g, %d runs" % (r["candidate"], r["chi2_drop"], r["runs"]))
t = j.get("timing", {})
print("wall %s s%s" % (sys.argv[2], "".join(", %s %s" % (k, v) for k, v in t.items() if not isinstance(v, (dict, list)))))
EOT
echo "results in $out"
