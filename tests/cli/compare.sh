#!/usr/bin/env bash
# End-to-end: `ballast stats` and `ballast compare` on generated sets: files, contents, verdicts,
# units, bad input; the report rendered in headless Chromium with no script errors. The screenshot
# is kept as an artefact: <build>/test-artefacts/compare/report.png (beside <build>/bin/).
# Usage: bash compare.sh <path-to-ballast> <source-dir>
. "$(dirname "$0")/lib/preamble.sh"
source "$(dirname "$0")/lib/resources.sh"
need_program gnuplot_bin gnuplot-nox gnuplot || test_done  # `ballast compare` plots with it
artefacts="$(cd "$(dirname "$ballast")/.." && pwd)/test-artefacts/compare"

grep -q '^  stats ' <<<"$("$ballast" --help)" || fail "--help lists stats"
grep -q '^  compare ' <<<"$("$ballast" --help)" || fail "--help lists compare"
grep -q 'usage: ballast stats' <<<"$("$ballast" stats --help)" || fail "stats --help"
grep -q 'usage: ballast compare' <<<"$("$ballast" compare --help)" || fail "compare --help"

"$ballast" generate --count 80 --form equant --seed 11 --out "$tmp/eq" >/dev/null
"$ballast" generate --count 80 --form flat --seed 12 --out "$tmp/flat" >/dev/null

# --- stats: one set
out=$("$ballast" stats "$tmp/eq/rocks.shapes.json" --out "$tmp/s1" 2>/dev/null)
grep -q 'eq/rocks.shapes.json *80 ' <<<"$out" || fail "stats summary line: $out"
[ "$(wc -l < "$tmp/s1/shapes.csv")" -eq 81 ] || fail "shapes.csv: one header and 80 rows"
python3 - "$tmp/s1" <<'EOT' || fail "stats contents"
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/shapes.csv")))
assert len(rows) == 80 and rows[0]["name"] == "rock_000001", rows[0]
for r in rows:
    L, I, S = float(r["L_m"]), float(r["I_m"]), float(r["S_m"])
    assert L >= I >= S > 0, r
    assert int(r["vertices_filtered"]) - int(r["edges_filtered"]) + int(r["faces_filtered"]) == 2, r
    assert 0.022 <= float(r["sieve_size_m"]) < 0.032, r
    assert abs(float(r["elongation"]) - I / L) < 1e-12, r
s = json.load(open(d + "/summary.json"))
assert s["format"] == "ballast-stats-summary" and s["rocks"] == 80, s.keys()
assert "SI" in s["units"] and s["small_face_filter"]["min_face_area_fraction"] == 0.01
st = s["statistics"]
for k in ["faces_filtered", "vertices", "edges", "volume_m3", "surface_area_m2", "r_eq_m", "L_m", "I_m", "S_m",
          "elongation", "flatness", "L_over_S", "sphericity", "sot_F1", "sot_elongation", "sot_flatness",
          "sieve_size_m", "face_area_m2", "face_area_fraction", "face_angle_deg", "dihedral_angle_deg"]:
    assert k in st, k
assert st["face_angle_deg"]["pooled"] and "histogram" in st["face_angle_deg"]
assert 90 < st["face_angle_deg"]["mean"] < 130, st["face_angle_deg"]["mean"]
assert abs(st["face_area_fraction"]["mean"] * st["faces"]["mean"] - 1) < 0.05
assert st["elongation"]["ci_half_width"] > 0 and st["elongation"]["n"] == 80
assert "generator" in s["provenance"]
EOT
# Reproducible: the same input gives the same bytes.
"$ballast" stats "$tmp/eq/rocks.shapes.json" --out "$tmp/s1b" >/dev/null 2>&1
cmp -s "$tmp/s1/summary.json" "$tmp/s1b/summary.json" || fail "summary.json not reproducible"
cmp -s "$tmp/s1/shapes.csv" "$tmp/s1b/shapes.csv" || fail "shapes.csv not reproducible"
# --pooled: every per-face, per-corner and per-edge value.
"$ballast" stats "$tmp/eq/rocks.shapes.json" --out "$tmp/s1p" --pooled >/dev/null 2>&1
python3 - "$tmp/s1p" <<'EOT' || fail "pooled.csv"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/pooled.csv")))
st = json.load(open(sys.argv[1] + "/summary.json"))["statistics"]
for q in ["face_area_m2", "face_area_fraction", "face_angle_deg", "dihedral_angle_deg"]:
    v = [float(r["value"]) for r in rows if r["quantity"] == q]
    assert len(v) == st[q]["n"], (q, len(v), st[q]["n"])
    assert abs(sum(v) / len(v) - st[q]["mean"]) < 1e-9 * max(1, abs(st[q]["mean"])), q
first = [r for r in rows if r["name"] == "rock_000001" and r["quantity"] == "face_area_fraction"]
assert abs(sum(float(r["value"]) for r in first) - 1) < 1e-12
EOT
# Several sets: one folder each (folder names in front when the stems repeat).
"$ballast" stats "$tmp/eq/rocks.shapes.json" "$tmp/flat/rocks.shapes.json" --out "$tmp/s2" >/dev/null 2>&1
[ -s "$tmp/s2/eq_rocks/summary.json" ] && [ -s "$tmp/s2/flat_rocks/shapes.csv" ] || fail "per-set folders: $(ls "$tmp/s2")"

# --- compare
out=$("$ballast" compare "$tmp/eq/rocks.shapes.json" "$tmp/eq/rocks.shapes.json" --out "$tmp/same" 2>/dev/null)
grep -q '^0 of [0-9]* statistics differ' <<<"$out" || fail "compare(A, A): $out"
out=$("$ballast" compare "$tmp/eq/rocks.shapes.json" "$tmp/flat/rocks.shapes.json" --out "$tmp/c" --label-a equant --label-b flat 2>/dev/null)
grep -q 'faces (filtered)' <<<"$out" || fail "seed table: $out"
[ -s "$tmp/c/report.html" ] && [ -s "$tmp/c/compare.json" ] || fail "compare outputs"
python3 - "$tmp/c/compare.json" "$tmp/same/compare.json" <<'EOT' || fail "compare.json contents"
import json, sys
c = json.load(open(sys.argv[1]))
assert c["format"] == "ballast-compare" and c["alpha"] == 0.05
assert "flatness" in c["differing_statistics"] and "L_over_S" in c["differing_statistics"], c["differing_statistics"]
s = {x["name"]: x for x in c["statistics"]}
f = s["flatness"]
assert f["a"]["mean"] > f["b"]["mean"] and f["ks"]["p"] < 1e-6 and f["anderson_darling"]["p"] <= 0.001, f
assert f["a"]["ci_low"] < f["a"]["mean"] < f["a"]["ci_high"]
assert c["seed_table"][0] == "faces_filtered" and "small_face_filter" in c
assert c["a"]["rocks"] == 80 and "generator" in c["a"]["provenance"]
same = json.load(open(sys.argv[2]))
assert same["differing_statistics"] == [] and all(x["ks"]["d"] == 0 for x in same["statistics"])
EOT
html="$tmp/c/report.html"
grep -q "The seed's check" "$html" || fail "report: seed table"
grep -q 'Small-face filter' "$html" || fail "report: filter stated"
grep -q 'class="gallery"' "$html" || fail "report: gallery"
grep -q 'Provenance' "$html" || fail "report: provenance"
grep -Eq '(src|href)="https?:' "$html" && fail "report: external resource"
[ "$(grep -o '<svg' "$html" | wc -l)" -ge 60 ] || fail "report: inline SVG plots"

# --- units: a native set in mm is converted and the conversion stated; a unit-less file with sizes
# 1000x off is refused until its unit is stated.
"$ballast" export "$tmp/eq/rocks.shapes.json" "$tmp/eq_mm.shapes.json" --units mm >/dev/null
out=$("$ballast" compare "$tmp/eq/rocks.shapes.json" "$tmp/eq_mm.shapes.json" --out "$tmp/u" 2>/dev/null)
grep -q 'note: Units differ: A is in m and B in mm' <<<"$out" || fail "unit conversion stated: $out"
python3 - "$tmp/u/compare.json" <<'EOT' || fail "mm set compared after conversion"
import json, sys
c = json.load(open(sys.argv[1]))
assert any("Units differ" in n for n in c["notes"]) and "mm" in c["b"]["units_in_file"]
s = {x["name"]: x for x in c["statistics"]}
assert not s["r_eq_m"]["differs"] and abs(s["r_eq_m"]["a"]["mean"] / s["r_eq_m"]["b"]["mean"] - 1) < 1e-9
EOT
python3 - "$tmp/eq/rocks.shapes.json" "$tmp/rock_mm.off" <<'EOT'
import json, sys
r = json.load(open(sys.argv[1]))["shapes"][0]
with open(sys.argv[2], "w") as f:
    f.write("OFF\n%d %d 0\n" % (len(r["vertices"]), len(r["faces"])))
    for v in r["vertices"]: f.write("%r %r %r\n" % tuple(1000 * x for x in v))
    for face in r["faces"]: f.write("%d %s\n" % (len(face), " ".join(map(str, face))))
EOT
"$ballast" compare "$tmp/rock_mm.off" "$tmp/eq/rocks.shapes.json" --units-a mm --out "$tmp/off" >/dev/null 2>&1 || fail "--units-a mm"

expect_error() {  # expected-code pattern command...
  local code=$1 pattern=$2; shift 2
  set +e; "$@" >/dev/null 2>"$tmp/stderr"; rc=$?; set -e
  msg=$(cat "$tmp/stderr")
  [ "$rc" -eq "$code" ] || fail "exit $rc (wanted $code) for: $*"
  [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "not one line: $msg"
  grep -q -- "$pattern" <<<"$msg" || fail "message '$msg' lacks '$pattern'"
}
expect_error 2 "declares no length unit: state it with --units-a mm" "$ballast" compare "$tmp/rock_mm.off" "$tmp/eq/rocks.shapes.json" --out "$tmp/e"
expect_error 2 "declares its units as \"m\"" "$ballast" compare "$tmp/eq/rocks.shapes.json" "$tmp/flat/rocks.shapes.json" --units-a mm --out "$tmp/e"
expect_error 2 "--units-b: expected m or mm" "$ballast" compare "$tmp/rock_mm.off" "$tmp/eq/rocks.shapes.json" --units-b cm --out "$tmp/e"
printf '{"format": "ballast-shapes", "version": 1, "units": "m", "provenance": {}, "shapes": []}\n' > "$tmp/empty.shapes.json"
expect_error 2 "A: .*empty.shapes.json holds no shapes" "$ballast" compare "$tmp/empty.shapes.json" "$tmp/eq/rocks.shapes.json" --out "$tmp/e"
expect_error 2 "SET 1: .*empty.shapes.json holds no shapes" "$ballast" stats "$tmp/empty.shapes.json" --out "$tmp/e"
# An invalid rock: a cube with one face turned inside out.
printf '%s\n' '{"format": "ballast-shapes", "version": 1, "units": "m", "provenance": {}, "shapes": [{"name": "bad",' \
  '"vertices": [[0,0,0],[1,0,0],[0,1,0],[1,1,0],[0,0,1],[1,0,1],[0,1,1],[1,1,1]],' \
  '"faces": [[0,4,6,2],[1,3,7,5],[0,1,5,4],[2,6,7,3],[0,1,3,2],[4,5,7,6]]}]}' > "$tmp/bad.shapes.json"
expect_error 2 "B: .*bad.shapes.json: shape 0 ('bad')" "$ballast" compare "$tmp/eq/rocks.shapes.json" "$tmp/bad.shapes.json" --out "$tmp/e"
expect_error 2 "SET 2: .*shape 0 ('bad')" "$ballast" stats "$tmp/eq/rocks.shapes.json" "$tmp/bad.shapes.json" --out "$tmp/e"
expect_error 2 "A: cannot open" "$ballast" compare "$tmp/missing.shapes.json" "$tmp/eq/rocks.shapes.json" --out "$tmp/e"
expect_error 2 "expected two sets A and B, got 1" "$ballast" compare "$tmp/eq/rocks.shapes.json" --out "$tmp/e"
expect_error 2 "expected at least one SET" "$ballast" stats --out "$tmp/e"
expect_error 2 "--out DIR is required" "$ballast" stats "$tmp/eq/rocks.shapes.json"
expect_error 2 "--alpha: expected a significance level" "$ballast" compare "$tmp/eq/rocks.shapes.json" "$tmp/eq/rocks.shapes.json" --alpha 2 --out "$tmp/e"
expect_error 2 "--min-face-fraction: expected a fraction" "$ballast" stats "$tmp/eq/rocks.shapes.json" --min-face-fraction -1 --out "$tmp/e"
expect_error 2 "install the Debian package gnuplot-nox" env PATH=/nonexistent "$ballast" compare "$tmp/eq/rocks.shapes.json" "$tmp/eq/rocks.shapes.json" --out "$tmp/e"
[ ! -e "$tmp/e" ] || fail "a failed run created its output directory"

# --- the report in headless Chromium: loads, no script errors, screenshot kept.
if need_program chromium_bin chromium chromium chromium-browser; then
  mkdir -p "$artefacts"
  cp "$html" "$artefacts/report.html"
  flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
         --disable-component-update --disable-sync --user-data-dir="$tmp/chr")
  timeout 120 "$chromium_bin" "${flags[@]}" --enable-logging=stderr --v=0 --dump-dom "file://$artefacts/report.html" \
    > "$tmp/dom.html" 2> "$tmp/chromium.log" || fail "chromium --dump-dom failed: $(tail -3 "$tmp/chromium.log")"
  grep -q 'data-loaded="yes"' "$tmp/dom.html" || fail "report did not finish loading in chromium"
  grep -q 'data-js-errors="0"' "$tmp/dom.html" || fail "script errors in the report"
  if grep -Ei 'Uncaught|CONSOLE\([0-9]+\).*error' "$tmp/chromium.log"; then fail "console errors in the report"; fi
  timeout 120 "$chromium_bin" "${flags[@]}" --screenshot="$artefacts/report.png" --window-size=1280,2000 \
    "file://$artefacts/report.html" >/dev/null 2>&1 || fail "chromium screenshot failed"
  [ -s "$artefacts/report.png" ] || fail "no screenshot"
  echo "report rendered in headless chromium without errors; screenshot: $artefacts/report.png"
fi
echo "stats/compare: all checks passed"
test_done
