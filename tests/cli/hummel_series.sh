#!/usr/bin/env bash
# End-to-end: a Hummel series over two packing seeds with the half-speed check, on a small sample
# (60 mm high, 10 kN) so that it runs in about a minute. The series' figures are recomputed here
# from the runs' CSV files; bad series options are refused in one line.
. "$(dirname "$0")/lib/preamble.sh"

source "$(dirname "$0")/lib/resources.sh"
# The runs write their reports with gnuplot: without it they are skipped (a failure under CI=true).
if need_program gnuplot gnuplot-nox gnuplot; then
  printf '[hummel]\nsample_height_m = 0.06\ntube_height_m = 0.4\nfill_height_m = 0.15\n' > "$tmp/small.toml"
  "$ballast" hummel --config "$tmp/small.toml" --count 60 --peak-force 10kN --seeds 1,2 --speed-check --no-vtk \
    --out "$tmp/s" > "$tmp/s.log"
  grep -q 'peak 10.0 kN over 2 seeds' "$tmp/s.log" || fail "series line: $(cat "$tmp/s.log")"
  for f in report.html summary.json seed_1/pack.shapes.json seed_2/pack.shapes.json seed_1/report.html \
           seed_1/peak_10kN/force_displacement.csv seed_2/peak_10kN/force_displacement.csv \
           seed_1_half_speed/peak_10kN/force_displacement.csv; do
    [ -s "$tmp/s/$f" ] || fail "series: missing $f"
  done
  python3 - "$tmp/s" <<'EOT' || fail "series figures"
import json, sys, csv, math, bisect
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
p = s["peaks"][0]
assert p["seeds"] == 2 and p["peak_force_target_N"] == 10e3
runs = {r["label"]: r for r in s["runs"]}
assert runs["seed 1 at half speed"]["plate_speed_m_s"] == 0.5 * runs["seed 1"]["plate_speed_m_s"]
frac, n = s["comparison"]["seating_fraction_of_peak"], s["comparison"]["points"]
def branch(sub):
    rows = list(csv.DictReader(open(d + "/" + sub + "/peak_10kN/force_displacement.csv")))
    seat = next(float(r["plate_displacement_m"]) for r in rows if r["phase"] == "load" and float(r["force_N"]) >= frac * 10e3)
    b = [(float(r["plate_displacement_m"]) - seat, float(r["force_N"])) for r in rows
         if r["phase"] == "load" and float(r["plate_displacement_m"]) >= seat]
    return b
def at(b, x):
    xs = [q[0] for q in b]
    i = bisect.bisect_left(xs, x)
    if i == 0: return b[0][1]
    if i == len(b): return b[-1][1]
    t = (x - xs[i - 1]) / max(xs[i] - xs[i - 1], 1e-300)
    return b[i - 1][1] + t * (b[i][1] - b[i - 1][1])
b1, b2, bh = branch("seed_1"), branch("seed_2"), branch("seed_1_half_speed")
rng = min(b[-1][0] for b in (b1, b2, bh))
assert abs(rng - p["compared_range_m"]) <= 1e-9 * rng
def rms(a, b): return math.sqrt(sum((at(a, rng * j / (n - 1)) - at(b, rng * j / (n - 1))) ** 2 for j in range(n)) / n)
want_seeds, want_speed = rms(b1, b2), rms(bh, b1)
got_seeds = p["rms_force_difference_between_seeds_N"]["rms_over_pairs"]
got_speed = p["speed_check"]["rms_force_difference_N"]
assert abs(got_seeds - want_seeds) <= 1e-6 * want_seeds, (got_seeds, want_seeds)
assert abs(got_speed - want_speed) <= 1e-6 * max(want_speed, 1.0), (got_speed, want_speed)
assert got_seeds > 0 and got_speed > 0, "different packs and speeds cannot give identical curves"
assert p["speed_check"]["quasi_static"] == (got_speed < got_seeds)
# Mean and spread of a result over the seeds, from the runs' own summaries.
dm = []
for sub in ("seed_1", "seed_2"):
    r = json.load(open(d + "/" + sub + "/peak_10kN/summary.json"))["result"]
    dm.append(r["breaks"])
m = sum(dm) / 2
assert abs(p["breaks"]["mean"] - m) < 1e-12 and abs(p["breaks"]["sd"] - abs(dm[0] - dm[1]) / math.sqrt(2)) < 1e-12
EOT
  # The saved pack repeats its run bit for bit when loaded again.
  "$ballast" hummel --config "$tmp/small.toml" --pack "$tmp/s/seed_2/pack.shapes.json" --peak-force 10kN --no-vtk \
    --out "$tmp/again" > /dev/null
  cmp -s "$tmp/again/peak_10kN/force_displacement.csv" "$tmp/s/seed_2/peak_10kN/force_displacement.csv" ||
    fail "loading the saved pack again gives another curve"
  for t in 'Force on the plate, peak 10 kN' 'plate displacement from the seating load (mm)' '>seed 1 at half speed<'; do
    grep -q "$t" "$tmp/s/report.html" || fail "series report: its plot lacks '$t'"
  done
  grep -q 'seed_2/report.html' "$tmp/s/report.html" || fail "series report does not link the runs"
fi

source "$(dirname "$0")/lib/expect_bad.sh"
expect_bad "--speed-check compares with the scatter" hummel --speed-check --out "$tmp/b1"
expect_bad "--seeds: seed 2 is given twice" hummel --seeds 1,2,2 --out "$tmp/b2"
expect_bad "--seeds: expected" hummel --seeds 1,x --out "$tmp/b3"
expect_bad "cannot be used with --pack" hummel --seeds 1,2 --pack "$tmp/s/seed_1/pack.shapes.json" --out "$tmp/b4"
expect_bad "not both" hummel --seed 1 --seeds 1,2 --out "$tmp/b5"
for b in b1 b2 b3 b4 b5; do [ ! -e "$tmp/$b" ] || fail "output left by a refused command ($b)"; done
echo "hummel_series: all checks passed"
test_done
