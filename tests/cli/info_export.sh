#!/usr/bin/env bash
# End-to-end: `ballast info` and `ballast export` on a small shape, round trips through every format,
# and the one-line errors with non-zero exit codes.
. "$(dirname "$0")/lib/preamble.sh"

# A unit cube as OFF (vertices in metres).
cat > "$tmp/cube.off" <<'EOT'
OFF
8 6 0
0 0 0
1 0 0
0 1 0
1 1 0
0 0 1
1 0 1
0 1 1
1 1 1
4 0 4 6 2
4 1 3 7 5
4 0 1 5 4
4 2 6 7 3
4 0 2 3 1
4 4 5 7 6
EOT

grep -q '^ballast [0-9]' <<<"$("$ballast" --version)" || fail "--version"
grep -q 'info' <<<"$("$ballast" --help)" || fail "--help lists commands"
grep -q 'usage: ballast info' <<<"$("$ballast" info --help)" || fail "info --help"

out=$("$ballast" info "$tmp/cube.off")
grep -Eq 'cube +6 +8 +12 +1000000\.0000' <<<"$out" || fail "info row: $out"

for ext in shapes.json obj stl txt vtp; do
  "$ballast" export "$tmp/cube.off" "$tmp/cube.$ext" >/dev/null || fail "export .$ext"
  [ -s "$tmp/cube.$ext" ] || fail "empty .$ext"
done
for ext in shapes.json obj stl txt; do
  "$ballast" info --json "$tmp/cube.$ext" | python3 -c '
import json, sys
r = json.load(sys.stdin)[0]
assert r["faces"] == 6 and r["vertices"] == 8, r
assert abs(r["volume_m3"] - 1.0) < 1e-6, r
' || fail "round trip through .$ext"
done
grep -q '"format": "ballast-shapes"' "$tmp/cube.shapes.json" || fail "native format header"

# Errors: one line, non-zero exit, nothing half-written.
expect_error() {  # expected-code pattern command...
  local code=$1 pattern=$2; shift 2
  set +e; msg=$("$@" 2>&1 >/dev/null); rc=$?; set -e
  [ "$rc" -eq "$code" ] || fail "exit $rc (wanted $code) for: $*"
  [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "not one line: $msg"
  grep -q "$pattern" <<<"$msg" || fail "message '$msg' lacks '$pattern'"
}
expect_error 2 "unknown command" "$ballast" frobnicate
expect_error 2 "cannot open" "$ballast" info "$tmp/missing.off"
expect_error 2 "unknown option --bogus" "$ballast" info --bogus 1 "$tmp/cube.off"
printf 'OFF\n8 6 0\n0 0 0\n1 0\n' > "$tmp/truncated.off"
expect_error 2 "truncated.off" "$ballast" info "$tmp/truncated.off"
sed 's/^4 2 6 7 3$/4 3 7 6 2/' "$tmp/cube.off" > "$tmp/flipped.off"
expect_error 2 "winding" "$ballast" info "$tmp/flipped.off"
expect_error 2 "expected IN and OUT" "$ballast" export "$tmp/cube.off"
expect_error 2 "unknown file extension\|extension" "$ballast" export "$tmp/cube.off" "$tmp/cube.xyz"
[ ! -e "$tmp/cube.xyz" ] || fail "a failed export left a file"
expect_error 2 "the folder $tmp/no/such/dir does not exist" "$ballast" export "$tmp/cube.off" "$tmp/no/such/dir/cube.off"
ls "$tmp/no" 2>/dev/null && fail "a failed export created a directory"
echo "info_export: all checks passed"
