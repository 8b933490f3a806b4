#!/usr/bin/env bash
# End-to-end: `ballast crush-test` and the default `ballast hummel` run, with the character of their
# curves asserted, mass conservation through every break, and bad input refused in one line.
. "$(dirname "$0")/lib/preamble.sh"

grep -q 'usage: ballast crush-test' <<<"$("$ballast" crush-test --help)" || fail "crush-test --help"
grep -q 'usage: ballast hummel' <<<"$("$ballast" hummel --help)" || fail "hummel --help"

source "$(dirname "$0")/lib/resources.sh"
# The plots and the Hummel report need gnuplot: without it the crush test runs with --no-plot and the
# Hummel run is skipped (a failure under CI=true).
plot=""
need_program gnuplot gnuplot-nox gnuplot || plot="--no-plot"
"$ballast" crush-test --seed 4 --out "$tmp/crush" $plot >/dev/null
for f in force_displacement.csv events.csv summary.json vtk/bodies.pvd; do [ -s "$tmp/crush/$f" ] || fail "crush-test: missing $f"; done
[ -n "$plot" ] || [ -s "$tmp/crush/force_displacement.svg" ] || fail "crush-test: no plot"
python3 - "$tmp/crush" <<'EOT' || fail "crush-test results"
import json, sys, csv
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
assert s["breaks"] >= 2, s["breaks"]
assert abs(s["volume_relative_change"]) < 1e-12
ev = list(csv.DictReader(open(d + "/events.csv")))
assert len(ev) == s["breaks"] and all(len(e["fragments"].split()) == 4 for e in ev)
assert all(float(e["von_mises_Pa"]) > float(e["strength_Pa"]) for e in ev)
EOT

if [ -z "$plot" ]; then
  # The default Hummel test (generated 22/32 mm rocks, 30 kN peak).
  "$ballast" hummel --out "$tmp/h" --no-vtk > "$tmp/h.log"
  grep -q 'peak 30.0 kN: reached' "$tmp/h.log" || fail "hummel summary line: $(cat "$tmp/h.log")"
  for f in pack.shapes.json pack.txt report.html summary.json peak_30kN/force_displacement.csv peak_30kN/psd.csv peak_30kN/events.csv peak_30kN/summary.json; do
    [ -s "$tmp/h/$f" ] || fail "hummel: missing $f"
  done
  python3 - "$tmp/h" <<'EOT' || fail "hummel curve character"
import json, sys, csv
d = sys.argv[1]
s = json.load(open(d + "/peak_30kN/summary.json"))
r = s["result"]
assert r["breaks"] >= 1, "no break at the default peak"
assert abs(r["mass_after_kg"] - r["mass_before_kg"]) <= 1e-9 * r["mass_before_kg"], "mass not conserved"
assert r["peak_force_N"] >= 30e3 and r["permanent_displacement_m"] > 0
rows = list(csv.DictReader(open(d + "/peak_30kN/force_displacement.csv")))
assert set(rows[0]) >= {"time_s", "plate_displacement_m", "crosshead_displacement_m", "force_N", "phase", "breaks"}
load = [(float(x["plate_displacement_m"]), float(x["force_N"])) for x in rows if x["phase"] == "load"]
# A rigid frame: the crosshead travels with the plate.
assert all(x["crosshead_displacement_m"] == x["plate_displacement_m"] for x in rows)
# Stiffening: the secant slope over the last third of the loading branch exceeds that over the middle third.
n = len(load)
def slope(a, b): return (load[b][1] - load[a][1]) / (load[b][0] - load[a][0])
assert slope(2 * n // 3, n - 1) > slope(n // 3, 2 * n // 3) > 0, "no stiffening"
assert float(rows[-1]["force_N"]) < 0.01 * 30e3 and rows[-1]["phase"] == "unload", "does not end unloaded"
psd = list(csv.DictReader(open(d + "/peak_30kN/psd.csv")))
assert float(psd[-1]["passing_before_percent"]) == 100.0 and float(psd[-1]["passing_after_percent"]) == 100.0
# Crushing makes fines: after loading at least as much passes every sieve as before.
assert all(float(p["passing_after_percent"]) >= float(p["passing_before_percent"]) - 1e-9 for p in psd)
EOT
  # The report: both plots (their titles, axis labels and legends) and the table of the run's
  # figures, the same as summary.json's.
  python3 - "$tmp/h" <<'EOT' || fail "hummel report"
import json, sys, re, html
d = sys.argv[1]
page = open(d + "/report.html").read()
r = json.load(open(d + "/summary.json"))["series"][0]
texts = set(html.unescape(t).strip() for t in re.findall(r"<text[^>]*>([^<]*)</text>", page))
for t in ("Hummel test: force on the plate", "plate displacement (mm)", "force (kN)", "peak 30 kN", "breaks (30 kN)",
          "Particle size distribution", "sieve aperture (mm)", "mass passing (%)", "before loading", "after 30 kN"):
    assert t in texts, "plot text missing: " + t
assert page.count("<svg") >= 2
table = re.search(r"<table>.*?</table>", page, re.S).group(0)
head = [html.unescape(h) for h in re.findall(r"<th(?:\s[^>]*)?>(.*?)</th>", table)]
cells = [re.sub(r"<[^>]+>", "", c) for c in re.findall(r"<td[^>]*>(.*?)</td>", table)]
row = dict(zip(head, cells))
def near(cell, value):  # the table prints 4 significant digits
    return abs(float(cell) - value) <= 5e-4 * abs(value)
assert near(row["peak target (kN)"], 1e-3 * r["peak_force_target_N"]), row
assert near(row["peak reached (kN)"], 1e-3 * r["peak_force_N"]), (row, r["peak_force_N"])
assert near(row["max displacement (mm)"], 1e3 * r["max_displacement_m"]), row
assert near(row["permanent (mm)"], 1e3 * r["permanent_displacement_m"]), row
assert int(row["breaks"]) == r["breaks"], (row, r["breaks"])
assert near(row["loading work (J)"], r["loading_work_J"]), row
assert row["outputs"] == "peak_30kN"
EOT
  # report-index reads the writer's summary.json (the names hummel_output.h declares): its card shows
  # the run's own figures.
  mkdir -p "$tmp/idx"
  ln -s "$tmp/h" "$tmp/idx/hummel"
  "$ballast" report-index "$tmp/idx" > /dev/null || fail "report-index on a hummel run"
  python3 - "$tmp/h" "$tmp/idx/index.html" <<'EOT' || fail "report-index's Hummel card"
import json, sys
r = json.load(open(sys.argv[1] + "/summary.json"))["series"][0]
page = open(sys.argv[2]).read()
want = "to 30 kN: peak force %.1f kN, %d breaks" % (1e-3 * r["peak_force_N"], r["breaks"])
assert want in page, want
EOT
fi

# Bad input: one line, exit 2.
source "$(dirname "$0")/lib/expect_bad.sh"
printf '[hummel]\nplate_speed_m_s = 0.1\nplate_sped = 2\n' > "$tmp/bad.toml"
expect_bad "bad.toml:3: hummel.plate_sped: unknown key" hummel --config "$tmp/bad.toml" --out "$tmp/b1"
"$ballast" generate --count 3 --grading 150/200 --out "$tmp/big" >/dev/null
expect_bad "do not fit the tube" hummel --shapes "$tmp/big/rocks.shapes.json" --out "$tmp/b2"
[ ! -e "$tmp/b2/summary.json" ] || fail "output written for rocks that do not fit"
expect_bad "--peak-force" hummel --peak-force 30kN,abc --out "$tmp/b3"
expect_bad "--settle settles a deposit given by --pack" hummel --settle --out "$tmp/b6"
# One thin layer of very soft rocks (k_v 1e6 N/m^3: a whole rock's volume of overlap carries about
# 10 N): the plate meets the base long before 30 kN.
printf '[hummel]\nrock_kv_N_m3 = 1e6\nmax_fill_rounds = 1\nfill_height_m = 0.02\n' > "$tmp/soft.toml"
expect_bad "cannot be reached before the plate meets the base" hummel --config "$tmp/soft.toml" --no-crush --no-vtk --out "$tmp/b5"
[ ! -e "$tmp/b5/summary.json" ] && [ ! -e "$tmp/b5/report.html" ] || fail "a summary was written for an unreachable peak"
expect_bad "--criterion" crush-test --criterion nope --out "$tmp/b4"
echo "crush_hummel: all checks passed"
test_done
