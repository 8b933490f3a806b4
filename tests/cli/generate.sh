#!/usr/bin/env bash
# End-to-end: `ballast generate` writes a recorded, reproducible, graded shape set (and OFF files),
# and every bad input is one line with a non-zero exit.
. "$(dirname "$0")/lib/preamble.sh"

grep -q 'generate' <<<"$("$ballast" --help)" || fail "--help lists generate"
grep -q 'usage: ballast generate' <<<"$("$ballast" generate --help)" || fail "generate --help"

out=$("$ballast" generate --count 40 --grading 22/32 --form mixed:0.3 --seed 5 --out "$tmp/a" --off)
grep -q 'wrote 40 rocks' <<< "$out" || fail "summary: $out"
[ -s "$tmp/a/rocks.shapes.json" ] || fail "no shape set"
[ "$(ls "$tmp/a/off" | grep -c '\.off$')" -eq 40 ] || fail "expected 40 OFF files"
"$ballast" generate --count 40 --grading 22/32 --form mixed:0.3 --seed 5 --out "$tmp/b" >/dev/null
cmp -s "$tmp/a/rocks.shapes.json" "$tmp/b/rocks.shapes.json" || fail "same seed, different bytes"
"$ballast" generate --count 40 --form mixed:0.3 --seed 6 --out "$tmp/c" >/dev/null
cmp -s "$tmp/a/rocks.shapes.json" "$tmp/c/rocks.shapes.json" && fail "another seed, same bytes"
python3 - "$tmp/a/rocks.shapes.json" <<'EOT' || fail "provenance / attributes"
import json, sys
s = json.load(open(sys.argv[1]))
g = s["provenance"]["generator"]
assert g["count"] == 40 and g["seed"] == 5 and g["grading_mm"] == [22.0, 32.0], g
assert g["form"]["spec"] == "mixed:0.3" and "hard_core_ratio" in g, g
r = s["provenance"]["result"]
assert r["accepted"] == 40 and "rejected" in r, r
forms = [x["attributes"]["form"] for x in s["shapes"]]
assert set(forms) <= {"flat", "equant"} and len(forms) == 40, forms
assert r["forms"]["flat"] == forms.count("flat"), r
assert all(0.022 <= x["attributes"]["sieve_size_m"] < 0.032 for x in s["shapes"])
EOT
"$ballast" info "$tmp/a/off/rock_000001.off" >/dev/null || fail "OFF readable"
# --mass: rocks are added until the total crosses the target, so the total (the rocks' volumes from
# `ballast info` times the density) is at least 0.5 kg and below it without the last rock.
out=$("$ballast" generate --mass 0.5 --out "$tmp/m")
"$ballast" info "$tmp/m/rocks.shapes.json" --json >"$tmp/m/info.json"
python3 - "$tmp/m" "$out" <<'EOT' || fail "--mass: $out"
import json, re, sys
d, out = sys.argv[1], sys.argv[2]
s = json.load(open(d + "/rocks.shapes.json"))
density = s["provenance"]["generator"]["density_kg_m3"]
masses = [r["volume_m3"] * density for r in json.load(open(d + "/info.json"))]
total = sum(masses)
assert total >= 0.5 > total - masses[-1], (total, masses[-1])
assert abs(s["provenance"]["result"]["total_mass_kg"] - total) < 1e-9 * total, s["provenance"]["result"]
printed = float(re.search(r"wrote %d rocks \(([0-9.]+) kg" % len(masses), out).group(1))
assert abs(printed - total) <= 0.0005, (printed, total)
EOT

# --match: distances before and after, settings found, all recorded.
"$ballast" generate --count 60 --form flat --hard-core 0.3 --seed 9 --out "$tmp/target" >/dev/null
out=$("$ballast" generate --count 20 --match "$tmp/target/rocks.shapes.json" --match-evaluations 30 --seed 2 --out "$tmp/fit")
grep -q 'settings found: hard-core ratio' <<< "$out" || fail "--match summary: $out"
grep -Eq '^  flatness +[0-9.]+ +[0-9.]+ +[0-9.]+ +[0-9.]+$' <<<"$out" || fail "--match table: $out"
grep -q 'counts after the filter: faces smaller than 1 %' <<< "$out" || fail "--match filter line: $out"
python3 - "$tmp/fit/rocks.shapes.json" <<'EOT' || fail "--match provenance"
import json, sys
s = json.load(open(sys.argv[1]))
m = s["provenance"]["match"]
assert m["total_after"] <= m["total_before"], m
assert set(m["distance_after"]) == {"faces", "vertices", "face_area_fraction", "face_angle", "dihedral_angle",
                                    "elongation", "flatness"}, m
assert m["settings_after"]["hard_core_ratio"] == s["provenance"]["generator"]["hard_core_ratio"]
assert m["settings_after"]["chip_mean_count"] == s["provenance"]["generator"]["chipping"]["mean_count"]
assert set(m["check"]["distance_after"]) == set(m["distance_after"]), m
assert m["filter"]["min_face_area_fraction"] == 0.01 and m["filter"]["min_edge_length_over_r_eq"] == 0.05, m
assert len(s["shapes"]) == 20
EOT

# Chipping: recorded in the provenance, a chip count per rock, more faces than without, reproducible.
"$ballast" generate --count 30 --chips 8 --chip-spread 0.5 --chip-depth 0.1/0.3 --seed 4 --out "$tmp/chip" >/dev/null
"$ballast" generate --count 30 --chips 8 --chip-spread 0.5 --chip-depth 0.1/0.3 --seed 4 --out "$tmp/chip2" >/dev/null
cmp -s "$tmp/chip/rocks.shapes.json" "$tmp/chip2/rocks.shapes.json" || fail "chipping: same seed, different bytes"
"$ballast" generate --count 30 --seed 4 --out "$tmp/nochip" >/dev/null
python3 - "$tmp/chip/rocks.shapes.json" "$tmp/nochip/rocks.shapes.json" <<'EOT' || fail "chipping provenance / faces"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
c = a["provenance"]["generator"]["chipping"]
assert c["mean_count"] == 8 and c["count_spread"] == 0.5 and c["depth_over_r_eq_uniform"] == [0.1, 0.3], c
assert b["provenance"]["generator"]["chipping"]["mean_count"] == 0
assert all("chips" in x["attributes"] for x in a["shapes"]) and not any("chips" in x["attributes"] for x in b["shapes"])
assert sum(x["attributes"]["chips"] for x in a["shapes"]) == a["provenance"]["result"]["chips"]["cut"]
fa = sum(len(x["faces"]) for x in a["shapes"]); fb = sum(len(x["faces"]) for x in b["shapes"])
assert fa > fb + 30 * 3, (fa, fb)
EOT

expect_error() {  # expected-code pattern command...
  local code=$1 pattern=$2; shift 2
  set +e; msg=$("$@" 2>&1 >/dev/null); rc=$?; set -e
  [ "$rc" -eq "$code" ] || fail "exit $rc (wanted $code) for: $*"
  [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "not one line: $msg"
  grep -q -- "$pattern" <<<"$msg" || fail "message '$msg' lacks '$pattern'"
}
expect_error 2 "--grading: expected a value, got ''" "$ballast" generate --count 5 --grading "" --out "$tmp/e"
expect_error 2 "--grading: expected LOWER/UPPER" "$ballast" generate --count 5 --grading 32/22 --out "$tmp/e"
expect_error 2 "--grading: expected LOWER/UPPER" "$ballast" generate --count 5 --grading 22/22 --out "$tmp/e"
expect_error 2 "--count: expected an integer from 1 to 10000000, got 0" "$ballast" generate --count 0 --out "$tmp/e"
expect_error 2 "--form: mixed:RATIO: the flat fraction must be from 0 to 1" "$ballast" generate --count 5 --form mixed:1.5 --out "$tmp/e"
expect_error 2 "--form: mixed:RATIO: the flat fraction must be from 0 to 1" "$ballast" generate --count 5 --form mixed:-0.1 --out "$tmp/e"
expect_error 2 "--form: expected equant" "$ballast" generate --count 5 --form round --out "$tmp/e"
expect_error 2 "--match: " "$ballast" generate --count 5 --match "$tmp/missing.shapes.json" --out "$tmp/e"
echo '{"format": "nonsense"' > "$tmp/broken.shapes.json"
expect_error 2 "--match: " "$ballast" generate --count 5 --match "$tmp/broken.shapes.json" --out "$tmp/e"
expect_error 2 "--match: searches one form class" "$ballast" generate --count 5 --form mixed:0.5 --match "$tmp/target/rocks.shapes.json" --out "$tmp/e"
expect_error 2 "exactly one of --count N and --mass KG" "$ballast" generate --out "$tmp/e"
expect_error 2 "--hard-core" "$ballast" generate --count 5 --hard-core 0.95 --out "$tmp/e"
expect_error 2 "--chips: expected a mean number of chips" "$ballast" generate --count 5 --chips -1 --out "$tmp/e"
expect_error 2 "--chips: expected a mean number of chips" "$ballast" generate --count 5 --chips 61 --out "$tmp/e"
expect_error 2 "--chip-spread: expected 0 to 1" "$ballast" generate --count 5 --chips 3 --chip-spread 2 --out "$tmp/e"
expect_error 2 "--chip-depth: expected LO/HI" "$ballast" generate --count 5 --chip-depth 0/0.2 --out "$tmp/e"
expect_error 2 "--chip-depth: expected LO/HI" "$ballast" generate --count 5 --chip-depth 0.1/1 --out "$tmp/e"
expect_error 2 "--chip-depth: expected LO/HI" "$ballast" generate --count 5 --chip-depth 0.3/0.2 --out "$tmp/e"
expect_error 2 "--chip-depth: expected LO/HI" "$ballast" generate --count 5 --chip-depth 0.2 --out "$tmp/e"
expect_error 2 "--min-face-fraction: expected" "$ballast" generate --count 5 --min-face-fraction -0.1 --out "$tmp/e"
expect_error 2 "--min-edge-ratio: expected" "$ballast" generate --count 5 --min-edge-ratio 1 --out "$tmp/e"
expect_error 2 "--match-evaluations: expected an integer from 1 to 100000" "$ballast" generate --count 5 --match-evaluations 0 --out "$tmp/e"
expect_error 2 "--out DIR is required" "$ballast" generate --count 5
[ ! -e "$tmp/e" ] || fail "a failed run created its output directory"
echo "generate: all checks passed"
