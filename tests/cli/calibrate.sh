#!/usr/bin/env bash
# End-to-end: `ballast calibrate` on a recording made by `ballast make-recording` with a hidden,
# non-default stiffness (another packing seed, sensor noise, mm and kN, semicolons and decimal
# commas), on the small device (60 mm sample, 8 kN) so that it runs in a few minutes:
#   - the campaign writes its whole output set and its 95 % interval holds the hidden k_v;
#   - kill -9 in mid-campaign, then --resume, gives the same calibration.json numbers;
#   - mpirun -np 2 gives the same numbers as the serial campaign;
#   - bad recordings and configs are one line and exit 2, and nothing in DIR is lost.
. "$(dirname "$0")/lib/preamble.sh"
. "$src/tests/cli/lib/expect_bad.sh"
. "$src/tests/cli/lib/resources.sh"
. "$src/tests/cli/lib/mpi.sh"

cat > "$tmp/truth.toml" <<'EOF'
[hummel]
sample_height_m = 0.06
tube_height_m = 0.4
fill_height_m = 0.15
rock_kv_N_m3 = 8e10
EOF
"$ballast" make-recording --config "$tmp/truth.toml" --count 60 --peak-force 8kN --seed 101 --force-noise-N 15 \
  --samples 1500 --out "$tmp/rec/lab_8kN.csv" > "$tmp/make.log" || fail "make-recording: $(cat "$tmp/make.log")"
[ -s "$tmp/rec/lab_8kN.truth.json" ] || fail "no answer key beside the recording"
grep -q '^time \[s\];displacement \[mm\];force \[kN\]$' "$tmp/rec/lab_8kN.csv" || fail "recording header"
# The recording holds its peak (the press logs where it reverses): its largest force is the run's peak
# within the sensor noise (15 N), and the even samples are all there besides.
python3 - "$tmp/rec/lab_8kN.csv" "$tmp/rec/lab_8kN.truth.json" <<'EOT' || fail "the recording's peak (above)"
import json, sys
rows = [l.strip().split(";") for l in open(sys.argv[1]) if l[0].isdigit()]
force_N = [1e3 * float(r[2].replace(",", ".")) for r in rows]
truth = json.load(open(sys.argv[2]))
peak = truth["result"]["peak_force_N"]
assert abs(max(force_N) - peak) < 100, (max(force_N), peak)
assert len(rows) in (truth["samples"], truth["samples"] + 1), (len(rows), truth["samples"])
EOT

cat > "$tmp/calib.toml" <<EOF
[calibration]
seeds = [1, 2]
scatter_seeds = [3, 4, 5, 6]
rock_count = 60
design_points = 6
zoom_points = 4
posterior_points = 3
pack_cache = "packs"

[scenario]
sample_height_m = 0.06
tube_height_m = 0.4
fill_height_m = 0.15

[[recording]]
file = "rec/lab_8kN.csv"
peak_force_N = 8000

[[parameter]]
key = "rock_kv_N_m3"
min = 2e10
max = 6e11
scale = "log"
EOF

# An uninterrupted campaign.
"$ballast" calibrate "$tmp/rec/lab_8kN.csv" --config "$tmp/calib.toml" --out "$tmp/c" > "$tmp/c.log" 2>&1 ||
  fail "calibrate: $(tail -n 3 "$tmp/c.log")"
for f in calibration.json evaluations.csv report.html journal.jsonl best/peak_8kN_seed_1.csv best/peak_8kN_seed_2.csv; do
  [ -s "$tmp/c/$f" ] || fail "calibrate: missing $f"
done
runs=$(grep -c '^calibrate: \[' "$tmp/c.log")
python3 - "$tmp/c" "$runs" <<'EOT' || fail "calibration.json"
import json, sys, csv
d = sys.argv[1]
assert int(sys.argv[2]) == 34, ("one progress line per run", sys.argv[2])
j = json.load(open(d + "/calibration.json"))
p = j["parameters"][0]
assert p["key"] == "rock_kv_N_m3"
assert p["lo95"] <= 8e10 <= p["hi95"], ("the hidden k_v 8e10 is outside the 95 % interval", p)
assert p["lo95"] < p["median"] < p["hi95"] and 2e10 <= p["best"] <= 6e11, p
print("rock_kv_N_m3: best %.3g, 95 %% %.3g .. %.3g, determined %s" % (p["best"], p["lo95"], p["hi95"], p["determined"]))
assert j["chi2_per_dof"] > 0 and j["misfit"]["by_phase"]["loading_low"]["dof"] == 2
assert j["noise"]["scatter_packs"] == 6 and len(j["noise"]["features"]) == 8
assert all(f["scatter_sd"] > 0 for f in j["noise"]["features"])
rows = [r for r in csv.reader(l for l in open(d + "/evaluations.csv") if not l.startswith("#"))]
assert rows[0][:4] == ["stage", "point", "seed", "rock_kv_N_m3"], rows[0]
assert len(rows) - 1 == j["runs"] == 34
EOT
grep -q 'data-js-errors' "$tmp/c/report.html" || fail "report page"
grep -c '<svg' "$tmp/c/report.html" | grep -q '^[3-9]' || fail "report plots"

# Compare two calibration.json files on everything but the timing.
same() {
  python3 - "$1" "$2" <<'EOT'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
for x in (a, b):
    x.pop("timing")
if a != b:
    for k in a:
        if a[k] != b.get(k):
            print("differs:", k)
    sys.exit(1)
EOT
}

# kill -9 in mid-campaign, then --resume.
"$ballast" calibrate "$tmp/rec/lab_8kN.csv" --config "$tmp/calib.toml" --out "$tmp/k" > "$tmp/k.log" 2>&1 &
pid=$!
for _ in $(seq 600); do
  [ -f "$tmp/k/journal.jsonl" ] && [ "$(wc -l < "$tmp/k/journal.jsonl")" -ge 12 ] && break
  sleep 0.2
done
kill -9 "$pid" 2>/dev/null || fail "the campaign ended before it could be killed"
wait "$pid" 2>/dev/null || true
[ ! -f "$tmp/k/calibration.json" ] || fail "a killed campaign left calibration.json"
before=$(wc -l < "$tmp/k/journal.jsonl")
"$ballast" calibrate "$tmp/rec/lab_8kN.csv" --config "$tmp/calib.toml" --resume "$tmp/k" > "$tmp/r.log" 2>&1 ||
  fail "resume: $(tail -n 3 "$tmp/r.log")"
grep -q "resuming from .* ($((before - 1)) runs in the journal)" "$tmp/r.log" || fail "resume line: $(head -n 3 "$tmp/r.log")"
same "$tmp/c/calibration.json" "$tmp/k/calibration.json" || fail "resumed campaign differs from the uninterrupted one"
expect_bad "a journal of an earlier campaign" calibrate "$tmp/rec/lab_8kN.csv" --config "$tmp/calib.toml" --out "$tmp/k"

# MPI: two ranks give the same numbers.
if need_program mpirun openmpi-bin mpirun; then
  mpirun_2 "$ballast" calibrate "$tmp/rec/lab_8kN.csv" --config "$tmp/calib.toml" --out "$tmp/m" > "$tmp/m.log" 2>&1 ||
    fail "mpirun: $(tail -n 5 "$tmp/m.log")"
  grep -q 'on 2 MPI ranks' "$tmp/m.log" || fail "mpirun did not spread the runs: $(head -n 2 "$tmp/m.log")"
  same "$tmp/c/calibration.json" "$tmp/m/calibration.json" || fail "mpirun -np 2 differs from the serial campaign"
fi

# Bad recordings: one line, exit 2, nothing in DIR lost (a config that names no recording file).
mkdir -p "$tmp/keep"
python3 - "$tmp/calib.toml" > "$tmp/norec.toml" <<'EOT'
import sys
text = open(sys.argv[1]).read()
a = text.index("[[recording]]")
b = text.index("[[parameter]]")
print(text[:a] + text[b:])
EOT
echo precious > "$tmp/keep/notes.txt"
printf 'a,b\n1,2\n' > "$tmp/nohead.csv"
expect_bad "nohead.csv:1:" calibrate "$tmp/nohead.csv" --config "$tmp/norec.toml" --out "$tmp/keep"
sed '5s/;[^;]*$/;abc/' "$tmp/rec/lab_8kN.csv" > "$tmp/text.csv"
expect_bad "text.csv:5:" calibrate "$tmp/text.csv" --config "$tmp/norec.toml" --out "$tmp/keep"
python3 - "$tmp/rec/lab_8kN.csv" > "$tmp/loadonly.csv" <<'EOT'
import sys
lines = open(sys.argv[1]).read().splitlines()
head, rows = lines[:2], lines[2:]
peak = max(range(len(rows)), key=lambda i: float(rows[i].split(';')[2].replace(',', '.')))
print('\n'.join(head + rows[:peak + 1]))
EOT
expect_bad "no unloading branch" calibrate "$tmp/loadonly.csv" --config "$tmp/norec.toml" --out "$tmp/keep"
sed '2s/force \[kN\]/force [lbf]/' "$tmp/rec/lab_8kN.csv" > "$tmp/unit.csv"
expect_bad "unit.csv:2: column 'force [lbf]'" calibrate "$tmp/unit.csv" --config "$tmp/norec.toml" --out "$tmp/keep"
printf '[[parameter]]\nkey = "no_such_key"\nmin = 1\nmax = 2\n' > "$tmp/badkey.toml"
expect_bad "not a numeric key" calibrate "$tmp/rec/lab_8kN.csv" --config "$tmp/badkey.toml" --out "$tmp/keep"
printf '[[parameter]]\nkey = "rock_kv_N_m3"\nmin = 5\nmax = 2\n' > "$tmp/badrange.toml"
expect_bad "expected max > min" calibrate "$tmp/rec/lab_8kN.csv" --config "$tmp/badrange.toml" --out "$tmp/keep"
printf '[[parameter]]\nkey = "deposit_friction_deg"\nmin = 5\nmax = 20\n' > "$tmp/depkey.toml"
expect_bad "shapes the deposit" calibrate "$tmp/rec/lab_8kN.csv" --config "$tmp/depkey.toml" --out "$tmp/keep"
printf '[[parameter]]\nkey = "rock_kv_N_m3"\nmin = 5e9\nmax = 5e11\nscale = "log"\n' > "$tmp/softkv.toml"
expect_bad "below deposit_kv_N_m3" calibrate "$tmp/rec/lab_8kN.csv" --config "$tmp/softkv.toml" --out "$tmp/keep"
[ "$(cat "$tmp/keep/notes.txt")" = precious ] || fail "a refused calibration touched DIR"
[ "$(ls "$tmp/keep")" = notes.txt ] || fail "a refused calibration wrote into DIR: $(ls "$tmp/keep")"
test_done
