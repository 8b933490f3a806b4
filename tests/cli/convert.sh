#!/usr/bin/env bash
# End-to-end: `ballast make-scans` then `ballast convert` in batch (a folder, a quoted glob, a bad file),
# the outputs (.off per rock, shapes.shapes.json with provenance, convert.json, index.html), the exit
# codes (1 if any input failed, 2 for bad usage) and the one-line error naming the bad file.
. "$(dirname "$0")/lib/preamble.sh"

"$ballast" make-scans --out "$tmp/scans" --count 4 --seed 11 --triangles 6000 --faces 8:14 > "$tmp/make.txt"
[ "$(ls "$tmp/scans"/*.truth.json | wc -l)" -eq 4 ] || fail "make-scans: expected 4 truth files"
grep -q 'faces, ' "$tmp/make.txt" || fail "make-scans: no summary"
# Same seed, same scans.
"$ballast" make-scans --out "$tmp/again" --count 4 --seed 11 --triangles 6000 --faces 8:14 > /dev/null
for f in "$tmp/scans"/*; do cmp -s "$f" "$tmp/again/$(basename "$f")" || fail "make-scans is not reproducible: $f"; done

# A folder and a quoted glob, plus a corrupt file: the good ones convert, the bad one is named, exit 1.
mkdir "$tmp/more"
cp "$tmp/scans"/synth_000_* "$tmp/more/"
printf 'solid broken\nfacet normal 0 0 1\n outer loop\n vertex 0 0\n' > "$tmp/more/broken.stl"
set +e
"$ballast" convert "$tmp/scans" "$tmp/more/*.stl" --out "$tmp/out" --html > "$tmp/stdout.txt" 2> "$tmp/stderr.txt"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "convert with one bad file: exit code $rc, expected 1"
[ "$(wc -l < "$tmp/stderr.txt")" -eq 1 ] || fail "expected exactly one error line, got: $(cat "$tmp/stderr.txt")"
grep -q 'broken.stl' "$tmp/stderr.txt" || fail "the error does not name the bad file"
# One line per converted scan, its rms beside its convex hull's.
[ "$(grep -c ' faces, rms .* % r_eq (convex hull .* %), Hausdorff .* % r_eq (convex hull .* %)' "$tmp/stdout.txt")" -eq 5 ] ||
  fail "expected 5 lines naming the fit's and the hull's figures: $(cat "$tmp/stdout.txt")"
ls "$tmp/out"/*.off > /dev/null || fail "no .off written"
[ -f "$tmp/out/shapes.shapes.json" ] || fail "no shape set"
[ -f "$tmp/out/index.html" ] || fail "no html page"
grep -q '<canvas' "$tmp/out/index.html" || fail "html page without views"

python3 - "$tmp" <<'PY'
import json, sys, os, math
tmp = sys.argv[1]
report = json.load(open(os.path.join(tmp, "out", "convert.json")))
records = report["records"]
bad = [r for r in records if "error" in r]
good = [r for r in records if "error" not in r]
assert len(bad) == 1 and "broken.stl" in bad[0]["input"], bad
assert len(good) == 5, [r["input"] for r in good]   # 4 scans + 1 copy (the other copy is the same stem: renamed)
keys = ["input", "units", "units_inferred", "triangles", "points", "holes", "nonmanifold_edges", "faces", "vertices",
        "volume_scan_m3", "volume_poly_m3", "r_eq_m", "hausdorff_rel", "rms_rel", "convexity", "seconds", "warnings",
        "hull_rms_rel", "hull_hausdorff_rel", "selection"]
for r in good:
    for k in keys:
        assert k in r, (k, r["input"])
    truth = json.load(open(os.path.join(tmp, "scans", os.path.basename(r["input"]).rsplit(".", 1)[0] + ".truth.json")))
    assert r["units"] == truth["units"], (r["input"], r["units"])
    assert abs(r["volume_poly_m3"] - truth["volume_m3"]) <= 0.01 * truth["volume_m3"], (r["input"], r["volume_poly_m3"], truth["volume_m3"])
    # Against the noisy scan (noise up to 1 % r_eq): rms near the noise; the bar on Hausdorff to the truth
    # is tested in test_convert_synthetic.cpp.
    assert r["rms_rel"] <= 0.015, (r["input"], r["rms_rel"])
    assert r["hausdorff_rel"] <= 0.25, (r["input"], r["hausdorff_rel"])
    # The face-count bar is tested on many rocks in test_convert_synthetic.cpp; here, rocks without holes.
    if truth["scan"]["holes"] == 0 and truth["min_face_fraction"] >= 0.01:
        assert r["faces"] == truth["faces"], (r["input"], r["faces"], truth["faces"])
    assert os.path.exists(os.path.join(tmp, "out", r["output"]))
    # The default chooses by fidelity: no worse than the hull, the target stated.
    assert r["selection"]["rule"] == "fidelity", r["selection"]
    assert r["selection"]["target_met"] and r["rms_rel"] <= r["selection"]["target_rms_rel"], (r["input"], r["selection"])
    assert r["rms_rel"] <= r["hull_rms_rel"], (r["input"], r["rms_rel"], r["hull_rms_rel"])
assert report["options"]["angle_deg"] is None and report["options"]["tolerance"] is None, report["options"]
assert report["options"]["default_tolerance"] == 0.03, report["options"]
shapes = json.load(open(os.path.join(tmp, "out", "shapes.shapes.json")))
assert shapes["format"] == "ballast-shapes"
assert len(shapes["shapes"]) == 5
assert len(shapes["provenance"]["sources"]) == 5
assert shapes["provenance"]["options"]["max_faces"] == 40
PY

# The set reads back with `ballast info`.
grep -q '5 shapes' <<<"$("$ballast" info "$tmp/out/shapes.shapes.json")" || fail "info cannot read the converted set"

# Options: --max-faces caps the count; --units mm on a metre file warns of an implausible size.
"$ballast" convert "$tmp/scans/synth_001"*.ply --out "$tmp/capped" --max-faces 6 --quiet
python3 -c "import json,sys; r=json.load(open('$tmp/capped/convert.json'))['records'][0]; assert r['faces'] <= 6, r['faces']"
"$ballast" convert "$tmp/scans/synth_001"*.ply --out "$tmp/mm" --units mm > "$tmp/mm.txt"
grep -q 'implausible size: .* mm across .*(--units m)' "$tmp/mm.txt" || fail "--units mm on metres: no warning: $(cat "$tmp/mm.txt")"
python3 - "$tmp" <<'PY' || fail "--units mm on metres: the record lacks the warning"
import json, os, sys
mm = json.load(open(os.path.join(sys.argv[1], "mm", "convert.json")))["records"][0]
assert mm["units"] == "mm" and any("implausible size" in w for w in mm["warnings"]), mm
m = json.load(open(os.path.join(sys.argv[1], "capped", "convert.json")))["records"][0]
assert not any("implausible" in w for w in m["warnings"]), m  # in metres the same file is plausible
PY

# --angle alone: that one segmentation, the hull's figures still written; --compare-hull is still accepted.
"$ballast" convert "$tmp/scans/synth_001"*.ply --out "$tmp/angle" --angle 12 --compare-hull --quiet
python3 - "$tmp/angle/convert.json" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
r = report["records"][0]
assert report["options"]["angle_deg"] == 12, report["options"]
assert r["selection"]["rule"] == "angle" and r["selection"]["target_rms_rel"] is None, r["selection"]
assert r["segmentation"]["angle_deg"] == 12, r["segmentation"]
assert r["hull_rms_rel"] > 0 and r["hull_hausdorff_rel"] > 0, r
PY

# Bad usage: exit 2 with one line.
set +e
"$ballast" convert "$tmp/scans" --out "$tmp/x" --angle 90 2> "$tmp/usage.txt"; rc=$?
set -e
[ "$rc" -eq 2 ] || fail "bad --angle: exit code $rc, expected 2"
grep -q -- '--angle' "$tmp/usage.txt" || fail "bad --angle: message does not name the option"
set +e
"$ballast" convert "$tmp/scans" --out "$tmp/x" --units furlongs 2> "$tmp/usage.txt"; rc=$?
set -e
[ "$rc" -eq 2 ] || fail "bad --units: exit code $rc, expected 2"
grep -q -- '--units' "$tmp/usage.txt" || fail "bad --units: message does not name the option"
set +e
"$ballast" convert --out "$tmp/x" 2> /dev/null; rc=$?
set -e
[ "$rc" -eq 2 ] || fail "no inputs: exit code $rc, expected 2"
# A missing file is bad usage (exit 2, before any work: no output folder), as the README says; a file
# that exists but fails to convert is exit 1 (above).
set +e
"$ballast" convert "$tmp/nothing_here.stl" --out "$tmp/y" 2> "$tmp/missing.txt"; rc=$?
set -e
[ "$rc" -eq 2 ] || fail "missing file: exit code $rc, expected 2"
grep -q 'nothing_here.stl' "$tmp/missing.txt" || fail "missing file not named"
[ ! -e "$tmp/y" ] || fail "missing file: the output folder was created"
echo "convert: ok"
