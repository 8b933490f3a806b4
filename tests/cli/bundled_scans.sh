#!/usr/bin/env bash
# The bundled scans (scans/) are what scripts/make-bundled-scans.sh makes, byte for byte (nothing there
# is kept by hand), and they are what scans/README.md says: 12 ballast-sized Voronoi rocks (sieve size
# 22-32 mm) in the stated mixture of forms, chipped, with holes, noise, both units and their truth.
# Usage: bash bundled_scans.sh <path-to-ballast> <source-dir>
. "$(dirname "$0")/lib/preamble.sh"

BALLAST=$ballast bash "$src/scripts/make-bundled-scans.sh" "$tmp/scans" >"$tmp/make.log" 2>&1 \
  || fail "make-bundled-scans.sh: $(tail -1 "$tmp/make.log")"
(cd "$src/scans" && ls synth_* | sort) >"$tmp/committed.txt"
(cd "$tmp/scans" && ls synth_* | sort) >"$tmp/made.txt"
diff -u "$tmp/committed.txt" "$tmp/made.txt" >"$tmp/names.diff" \
  || fail "scans/ and the script's output hold different files (run bash scripts/make-bundled-scans.sh): $(tr '\n' ' ' <"$tmp/names.diff")"
while read -r f; do
  cmp -s "$src/scans/$f" "$tmp/scans/$f" || fail "scans/$f differs from what scripts/make-bundled-scans.sh makes"
done <"$tmp/committed.txt"
[ -z "$(ls -A "$tmp/scans" | grep -v '^synth_')" ] || fail "the script left other files: $(ls -A "$tmp/scans")"

# What the files hold, from their truth: the grading, the mixture, chips, holes, units, formats.
python3 - "$src/scans" <<'EOT' || fail "bundled scans are not as scans/README.md says"
import glob, json, os, sys
truths = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(sys.argv[1], "*.truth.json")))]
assert len(truths) == 12, len(truths)
for t in truths:
    assert 0.022 <= t["sieve_size_m"] < 0.032, (t["scan"]["file"], t["sieve_size_m"])
    assert t["rock"]["generator"].startswith("ballast generate"), t["rock"]
    assert t["min_face_fraction"] >= 0.01, (t["scan"]["file"], t["min_face_fraction"])
    assert os.path.exists(os.path.join(sys.argv[1], t["scan"]["file"]))
forms = [t["scan"]["form"] for t in truths]
assert (forms.count("equant"), forms.count("flat"), forms.count("elongated")) == (6, 3, 3), forms
assert sum(t["rock"]["chips"] for t in truths) >= 12 * 4, [t["rock"]["chips"] for t in truths]
assert sum(t["scan"]["holes"] > 0 for t in truths) == 3
assert sorted(set(t["units"] for t in truths)) == ["m", "mm"]
assert sorted(set(t["scan"]["file"].rsplit(".", 1)[1] for t in truths)) == ["obj", "ply", "stl"]
EOT

# The options check their input: one line, exit 2.
expect_error() {  # pattern command...
  local pattern=$1; shift
  set +e; msg=$("$@" 2>&1 >/dev/null); rc=$?; set -e
  [ "$rc" -eq 2 ] || fail "exit $rc (wanted 2) for: $*"
  [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "not one line: $msg"
  grep -q -- "$pattern" <<<"$msg" || fail "message '$msg' lacks '$pattern'"
}
expect_error "only with --rocks voronoi" "$ballast" make-scans --out "$tmp/x" --chips 3
expect_error "only with --rocks tangent" "$ballast" make-scans --out "$tmp/x" --rocks voronoi --faces 8:12
expect_error "--rocks: expected tangent or voronoi" "$ballast" make-scans --out "$tmp/x" --rocks cubes
expect_error "--form: expected .*mix:E:F:G" "$ballast" make-scans --out "$tmp/x" --form mix:1:1
expect_error "--form: expected .*mix:E:F:G" "$ballast" make-scans --out "$tmp/x" --form mix:0:0:0
expect_error "--grading: expected LOWER/UPPER" "$ballast" make-scans --out "$tmp/x" --rocks voronoi --grading 32/22
expect_error "--chip-depth: expected LO/HI" "$ballast" make-scans --out "$tmp/x" --rocks voronoi --chip-depth 0.3/0.1
expect_error "--regularise: expected" "$ballast" make-scans --out "$tmp/x" --rocks voronoi --regularise 0.5
[ ! -e "$tmp/x" ] || fail "a refused run created its output folder"
echo "bundled scans: all checks passed"
