#!/usr/bin/env bash
# The diagnosis's confusion matrix on the real simulator (docs/diagnose.md, "Proof"): for each hidden
# mechanism of the catalogue and for two negative controls, R realisations of six recordings on the
# small device (60 mm sample, 60 rocks; three samples to 5 kN and three to 10 kN, as a lab tests two peak
# loads of one material), each realisation on its own packing seeds (never the calibration's 1..PACKS) and
# sensor-noise seeds, 15 N force noise; then `ballast diagnose` with recordings/calib.toml's calibration
# (k_v and rock-rock friction free). The hidden base settings are recordings/truth.toml's (k_v 8e10,
# friction 24°) except in the control "shifted" (k_v 3e11, friction 16°).
#   [PACKS=N] bash scripts/bench-confusion.sh [OUT] [REALISATIONS] [MAGNITUDE]
# PACKS: the packs the scatter between packs is measured on (calib.toml's two seeds and PACKS - 2
# scatter seeds; default 16). CASES: a space-separated subset of the cases (default all). FIRST: the
# first realisation's number (default 1; realisations FIRST .. FIRST + REALISATIONS - 1, each with its
# own seeds: FIRST=4 runs fresh ones beside an OUT that holds 1-3).
# MAGNITUDE "a" (default) or "b" (the weaker one). One line per diagnosis goes to OUT/confusion.tsv as
# it finishes; a rerun into OUT skips the diagnoses already there (delete a line to redo it). The
# matrix (truth x verdict) is printed at the end. About 3-6 minutes per diagnosis on 2 cores.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ballast=${BALLAST:-$root/build/bin/ballast}
out=${1:-$root/out/confusion}
realisations=${2:-3}
magnitude=${3:-a}
packs=${PACKS:-16}
case "$packs" in '' | *[!0-9]*) echo "bench-confusion.sh: PACKS must be a whole number, got '$packs'" >&2; exit 2 ;; esac
[ "$packs" -ge 3 ] && [ "$packs" -lt 1000 ] || { echo "bench-confusion.sh: PACKS must be from 3 to 999 (the recordings use seeds from 1000), got $packs" >&2; exit 2; }
scatter=$(seq -s ', ' 3 "$packs")
case "$realisations" in '' | *[!0-9]*) echo "bench-confusion.sh: REALISATIONS must be a whole number, got '$realisations'" >&2; exit 2 ;; esac
first=${FIRST:-1}
case "$first" in '' | *[!0-9]*) echo "bench-confusion.sh: FIRST must be a whole number, got '$first'" >&2; exit 2 ;; esac
[ "$first" -ge 1 ] || { echo "bench-confusion.sh: FIRST must be 1 or more, got $first" >&2; exit 2; }
case "$magnitude" in a | b) ;; *) echo "bench-confusion.sh: MAGNITUDE must be a or b, got '$magnitude'" >&2; exit 2 ;; esac
mkdir -p "$out"
out=$(cd "$out" && pwd)  # absolute: calib.toml's pack_cache would otherwise be read relative to the case's folder
table="$out/confusion.tsv"
[ -f "$table" ] || printf 'case\tmagnitude\trealisation\ttruth\tverdict\tmechanism\tmisfit_before\tmisfit_after\tbest_screen\tparameter\tminutes\n' > "$table"

# The hidden effect of each case: its name (the candidate it should be named as, or "none") and the
# [hummel] lines that switch it on, per magnitude.
hidden() {  # case magnitude -> lines
  case "$1:$2" in
    frame_compliance:a) echo "frame_stiffness_N_m = 4e6" ;;
    frame_compliance:b) echo "frame_stiffness_N_m = 1e7" ;;
    wall_friction:a) echo "rock_steel_friction_deg = 5" ;;
    wall_friction:b) echo "rock_steel_friction_deg = 12" ;;
    weibull_strength:a) printf 'crush_criterion = "weibull"\nweibull_m = 2\n' ;;
    weibull_strength:b) printf 'crush_criterion = "weibull"\nweibull_m = 4\n' ;;
    size_effect:a) printf 'crush_criterion = "size-effect"\nsize_effect_alpha = 2.2\n' ;;
    size_effect:b) printf 'crush_criterion = "size-effect"\nsize_effect_alpha = 1.6\n' ;;
    contact_plasticity:a) printf 'normal_law = "elastoplastic"\nunloading_stiffness_ratio = 8\n' ;;
    contact_plasticity:b) printf 'normal_law = "elastoplastic"\nunloading_stiffness_ratio = 3\n' ;;
    rolling_resistance:a) printf 'rolling_law = "elastic-plastic"\nrolling_friction = 0.3\n' ;;
    rolling_resistance:b) printf 'rolling_law = "elastic-plastic"\nrolling_friction = 0.1\n' ;;
    rate_dependence:a) printf 'normal_law = "viscoelastic"\ncreep_fraction = 0.6\n' ;;
    rate_dependence:b) printf 'normal_law = "viscoelastic"\ncreep_fraction = 0.3\n' ;;
    control_none:*) ;;
    control_shifted:*) ;;
  esac
}
# rate_dependence comes last: a case's packing seeds follow its place in this list.
cases="frame_compliance wall_friction weibull_strength size_effect contact_plasticity rolling_resistance control_none control_shifted rate_dependence"
run_cases=${CASES:-$cases}
for c in $run_cases; do
  case " $cases " in *" $c "*) ;; *) echo "bench-confusion.sh: unknown case '$c' in CASES (expected some of: $cases)" >&2; exit 2 ;; esac
done

for r in $(seq "$first" $((first + realisations - 1))); do
  for c in $run_cases; do
    if awk -F'\t' -v c="$c" -v m="$magnitude" -v r="$r" '$1 == c && $2 == m && $3 == r { found = 1 } END { exit !found }' "$table"; then
      continue
    fi
    dir="$out/$c.$magnitude.$r"
    rm -rf "$dir"
    mkdir -p "$dir"
    {
      if [ "$c" = control_shifted ]; then
        sed -e 's/^rock_kv_N_m3 = .*/rock_kv_N_m3 = 3e11/' -e 's/^rock_friction_deg = .*/rock_friction_deg = 16/' "$root/recordings/truth.toml"
      else
        cat "$root/recordings/truth.toml"
      fi
      hidden "$c" "$magnitude"
    } > "$dir/truth.toml"
    # Packing seeds 1000 r + 10 k + sample: distinct per case, realisation and magnitude offset.
    index=$(echo "$cases" | tr ' ' '\n' | grep -n "^$c\$" | cut -d: -f1)
    offset=0
    [ "$magnitude" = b ] && offset=50
    base=$((1000 * r + 100 * index + offset))
    # recordings/calib.toml's [calibration] and [scenario] (pack_cache added: the cases share their packs),
    # then this case's recordings, then its free parameters.
    awk -v pc="pack_cache = \"$out/packs\"" -v sc="scatter_seeds = [$scatter]" \
      '/^\[\[recording\]\]/ { exit } /^\[calibration\]/ { print; print pc; next } /^scatter_seeds/ { print sc; next } { print }' \
      "$root/recordings/calib.toml" > "$dir/calib.toml"
    for k in 1 2 3 4 5 6; do
      peak=$([ $k -le 3 ] && echo 5 || echo 10)
      "$ballast" make-recording --config "$dir/truth.toml" --count 60 --peak-force ${peak}kN --seed $((base + k)) \
        --noise-seed $((base + k)) --force-noise-N 15 --samples 1500 --out "$dir/rec$k.csv" > /dev/null
      printf '\n[[recording]]\nfile = "rec%d.csv"\npeak_force_N = %d000\n' $k $peak >> "$dir/calib.toml"
    done
    { echo; sed -n '/^\[\[parameter\]\]/,$p' "$root/recordings/calib.toml"; } >> "$dir/calib.toml"
    t0=$(date +%s)
    "$ballast" diagnose --config "$dir/calib.toml" --out "$dir/dg" > "$dir/diagnose.log" 2>&1 || { echo "$c $r: diagnose failed (see $dir/diagnose.log)" >&2; continue; }
    t1=$(date +%s)
    truth=$c
    case "$c" in control_*) truth=none ;; esac
    python3 - "$dir/dg/diagnosis.json" "$c" "$magnitude" "$r" "$truth" $(((t1 - t0 + 30) / 60)) >> "$table" <<'EOT'
import json, sys
j = json.load(open(sys.argv[1]))
c, m, r, truth, minutes = sys.argv[2:7]
best = max((s for s in j["screening"] if s["ok"]), key=lambda s: s["chi2_drop_linear"])
par = ""
if j.get("answer"):
    p = j["answer"]["parameters"][-1]
    par = "%s=%.3g[%.3g,%.3g]" % (p["key"], p["best"], p["lo95"], p["hi95"])
print("\t".join([c, m, r, truth, j["verdict"], j["mechanism"] or "-", "%.2f" % j["misfit_before"], "%.2f" % j["misfit_after"],
                 "%s:%.2f" % (best["candidate"], best["chi2_drop_linear"]), par or "-", minutes]))
EOT
    tail -n 1 "$table"
  done
done

python3 - "$table" <<'EOT'
import collections, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])][1:]
named = collections.defaultdict(collections.Counter)
for row in rows:
    named[(row[0], row[1])][row[5] if row[4] == "mechanism" else row[4]] += 1
cols = sorted({k for c in named.values() for k in c})
print("\ncase (magnitude) | " + " | ".join(cols))
for key in sorted(named):
    print("%s (%s) | " % key + " | ".join(str(named[key][k]) for k in cols))
EOT
