#!/usr/bin/env bash
# End-to-end, issue 17: hostile inputs to the non-DEM commands. Each case is named after the behaviour
# it checks; every one must end in one line on stderr and the documented exit code, never a crash, a
# hang (a FIFO, a device), an unbounded read, a lost input or a half-written output set.
# `timeout` only turns a regression into a failure instead of a hung test; nothing here is timed.
. "$(dirname "$0")/lib/preamble.sh"
source "$src/tests/cli/lib/expect_bad.sh"
cd "$tmp"

# `expect_exit CODE TEXT ARGS...`: exit code CODE, exactly one line on stderr containing TEXT.
expect_exit() {
  local want_code=$1 want=$2; shift 2
  set +e
  msg=$(timeout 60 "$ballast" "$@" 2>&1 >/dev/null)
  code=$?
  set -e
  [ $code -eq "$want_code" ] || fail "exit code $code (expected $want_code) for $*: $msg"
  [ "$(echo "$msg" | wc -l)" -eq 1 ] || fail "more than one line for $*: $msg"
  grep -qF -- "$want" <<<"$msg" || fail "expected '$want' in: $msg"
}

cube_off() {
  printf 'OFF\n8 6 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n'
  printf '4 0 4 6 2\n4 1 3 7 5\n4 0 1 5 4\n4 2 6 7 3\n4 0 2 3 1\n4 4 5 7 6\n'
}
cube_off > cube.off

# --- readers: crashes and unbounded resources ---------------------------------------------------
# A text file named .pcd crashed PCL (SIGSEGV); now our header check refuses it.
printf 'hello\n' > hello.pcd
expect_exit 1 "hello.pcd:1" convert hello.pcd --out o_hello
head -c 4096 /dev/urandom > random.pcd
expect_exit 1 "random.pcd" convert random.pcd --out o_random
# A 200-byte header claiming 10^9 points took 11.7 GB before failing.
printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100000000\nHEIGHT 1\nPOINTS 100000000\nDATA binary\n' > lying.pcd
expect_exit 1 "announces 100000000 points" convert lying.pcd --out o_lying

# binary_compressed PCD data whose LZF stream does not fit crashed PCL (SIGSEGV, found by fuzz_pcd):
# our walk of the stream refuses a run past its end and a copy from before its start.
lzf_pcd() {  # $1 file, $2 the stream's bytes (printf format), $3 their count
  printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA binary_compressed\n' > "$1"
  python3 -c 'import struct,sys; sys.stdout.buffer.write(struct.pack("<II", int(sys.argv[1]), 48))' "$3" >> "$1"
  printf "$2" >> "$1"
}
lzf_pcd run_past_end.pcd '\037\000\000\000' 4
expect_exit 1 "run_past_end.pcd:9: binary_compressed data is corrupt (a literal run past the end" convert run_past_end.pcd --out o_lzf1
lzf_pcd copy_before_start.pcd '\040\000\000\000' 4
expect_exit 1 "binary_compressed data is corrupt (a copy from before the start" convert copy_before_start.pcd --out o_lzf2
# A NUL byte in a PCD header made PCL use freed memory (found by fuzz_pcd): the header must be text.
printf 'VERSION 0.7\nFIELDS x y z rgb\000\nSIZE 4 4 4 4\n' > nul_header.pcd
expect_exit 1 "nul_header.pcd:2: a control byte in the header" convert nul_header.pcd --out o_nul
# /dev/zero and /dev/urandom behind a scan's name were read until std::bad_alloc.
for ext in stl off obj; do
  ln -s /dev/zero "zero.$ext"
  ln -s /dev/urandom "urandom.$ext"
  expect_bad "zero.$ext: a character device" info "zero.$ext"
  expect_bad "urandom.$ext: a character device" info "urandom.$ext"
  expect_exit 1 "zero.$ext: a character device" convert "zero.$ext" --out "o_zero_$ext"
done
# A FIFO with no writer blocked info and convert forever.
mkfifo pipe.off pipe.stl
expect_bad "pipe.off: a FIFO" info pipe.off
expect_exit 1 "pipe.stl: a FIFO" convert pipe.stl --out o_pipe
# The size limit on inputs, and its variable.
BALLAST_MAX_INPUT_BYTES=100 expect_bad "BALLAST_MAX_INPUT_BYTES" info cube.off
BALLAST_MAX_INPUT_BYTES=banana expect_bad "BALLAST_MAX_INPUT_BYTES='banana'" info cube.off

# 1e400 in a shape set: exit 1 with the JSON library's text and no file named; now exit 2 with the line.
printf '{"format": "ballast-shapes", "version": 1, "units": "m",\n "shapes": [{"name": "a", "vertices": [[0, 0, 1e400]], "faces": []}]}\n' > overflow.shapes.json
expect_bad "overflow.shapes.json:2:47: the number 1e400 at shapes[0].vertices[0][2] is out of range" info overflow.shapes.json
# An OFF with a face index out of range: convert accepted it silently while info refused it.
cube_off | sed 's/^4 4 5 7 6$/4 4 5 7 9/' > bad_index.off
expect_bad "bad_index.off:16: vertex index 9 out of range" info bad_index.off
expect_exit 1 "bad_index.off:16: vertex index 9 out of range" convert bad_index.off --out o_bad_index
# 1e308 coordinates said "-nan ... collinear".
printf 'solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e308 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n' > huge.stl
expect_bad "huge.stl:5: triangle 0: the x coordinate 1e+308 is beyond" info huge.stl
grep -q nan <<<"$msg" && fail "huge.stl: the message still says nan: $msg"
[ ! -e o_hello/hello.off ] || fail "a failed conversion wrote an .off"

# --- outputs: data loss and partial sets --------------------------------------------------------
# convert DIR --out DIR overwrote the scan DIR/rock.off with its polyhedron.
mkdir scans
"$ballast" make-scans --out made --count 2 --seed 3 --triangles 2000 --format stl > /dev/null
cp made/*.stl scans/
cube_off > scans/rock.off
cp scans/rock.off rock.off.orig
expect_bad "is the input scans itself" convert scans --out scans
expect_bad "holds the input" convert scans/rock.off --out scans
expect_bad "inside the input folder" convert scans --out scans/out
cmp -s scans/rock.off rock.off.orig || fail "convert changed an input scan"
[ "$(ls scans | wc -l)" -eq 3 ] || fail "convert wrote into the input folder: $(ls scans)"

# An existing FILE as --out: exit 1 and a raw 'filesystem error'; now one line and exit 2 before any work.
echo "precious" > afile
expect_bad "--out afile: exists and is not a folder" convert scans --out afile
expect_bad "--out afile: exists and is not a folder" make-scans --out afile --count 1
expect_bad "--out afile: exists and is not a folder" generate --count 2 --out afile
expect_bad "--out afile: exists and is not a folder" stats cube.off --out afile
expect_bad "--out afile/sub: lies inside" stats cube.off --out afile/sub
expect_bad "OUT scans: is a folder" export cube.off scans
# export IN IN rewrote its input (found by scripts/probe-hostile.sh).
cp cube.off same.off
expect_bad "is the input file itself" export same.off same.off
cmp -s cube.off same.off || fail "export onto its input changed the input"
# A damaged file's 20 MB token was quoted whole in the one-line message (probe-hostile.sh).
{ printf 'OFF\n8 6 0\n'; head -c 20000000 /dev/zero | tr '\0' '7'; printf ' 0 0\n'; } > long_token.off
set +e; msg=$("$ballast" info long_token.off 2>&1 >/dev/null); set -e
[ "${#msg}" -lt 1200 ] && grep -qF "bytes left out" <<<"$msg" || fail "a long token's message is ${#msg} bytes: ${msg:0:200}"
# Option values: decimal numbers only, and an empty value is never the default (probe-hostile.sh).
expect_bad "--angle: expected a finite number in decimal notation, got '0x10'" convert cube.off --angle 0x10 --out o_hex
expect_bad "--units: expected a value, got ''" stats cube.off --units '' --out o_empty
[ ! -e o_hex ] && [ ! -e o_empty ] || fail "a refused option left an output folder"
[ "$(cat afile)" = precious ] || fail "the file given as --out was changed"

# An output folder keeps the user's files and gains the whole set; a rerun replaces only its own files.
mkdir conv
echo "my notes" > conv/notes.txt
"$ballast" convert scans --out conv --quiet
[ "$(cat conv/notes.txt)" = "my notes" ] || fail "convert lost a file of the output folder"
[ -f conv/convert.json ] && [ -f conv/shapes.shapes.json ] && [ -f conv/rock.off ] || fail "convert: incomplete set: $(ls conv)"
"$ballast" convert scans --out conv --quiet
[ "$(ls conv | grep -c '_2\.off$')" -eq 0 ] || fail "a second run converted its own outputs: $(ls conv)"
[ -z "$(ls -A . | grep 'ballast-stage')" ] || fail "a staging folder was left behind: $(ls -A)"

# stats on a full disk left shapes.csv without summary.json. A file-size limit makes the second, larger
# file fail as a full disk would (SIGXFSZ ignored, so the write returns EFBIG).
"$ballast" generate --count 3 --out gen --seed 2 > /dev/null
mkdir st
echo "old summary" > st/summary.json
set +e
msg=$( (trap '' XFSZ; ulimit -f 16; exec "$ballast" stats gen/rocks.shapes.json --out st) 2>&1 >/dev/null)
code=$?
set -e
[ $code -eq 2 ] || fail "stats on a full disk: exit code $code: $msg"
grep -q "summary.json" <<<"$msg" || fail "stats on a full disk: the message does not name the file: $msg"
[ ! -e st/shapes.csv ] || fail "stats on a full disk left shapes.csv without summary.json"
[ "$(cat st/summary.json)" = "old summary" ] || fail "stats on a full disk changed the old summary"
[ -z "$(ls -A . | grep 'ballast-stage')" ] || fail "a staging folder was left behind: $(ls -A)"

# --- the command line: exit codes and messages --------------------------------------------------
# convert of a missing file or an empty glob exited 1 (README: 2), after creating the output folder.
expect_bad "nothing_here.stl: no such file" convert nothing_here.stl --out o_missing
expect_bad "no file matches this pattern" convert 'none*.stl' --out o_missing
[ ! -e o_missing ] || fail "a refused convert created its output folder"
# make-scans --holes -1 became 0; --holes 1000 left 13 triangles; --min-crease -1 was accepted;
# --r-eq-mm 1e300 talked about the face fraction.
expect_bad "--holes: expected an integer from 0 to 20, got -1" make-scans --out o_ms --holes -1
expect_bad "--holes: expected an integer from 0 to 20, got 1000" make-scans --out o_ms --holes 1000 --triangles 1000
expect_bad "--min-crease: expected 0 to 45 degrees" make-scans --out o_ms --min-crease -1
expect_bad "--r-eq-mm: expected a mean r_eq from 0.001 to 100000 mm" make-scans --out o_ms --r-eq-mm 1e300
expect_bad "--triangles: expected an integer from 80 to 50000000" make-scans --out o_ms --triangles 4294967376
[ ! -e o_ms ] || fail "a refused make-scans created its output folder"
# generate --mass 1e9 grew without a cap (--count is capped).
expect_bad "--mass: expected at most" generate --mass 1e9 --out o_gen
expect_bad "--count: expected an integer from 1 to 10000000" generate --count 10000001 --out o_gen
expect_bad "--density: expected 1 to 100000" generate --count 1 --density 1e300 --out o_gen
# --seed 18446744073709551615 said "expected an integer": it is a valid seed; one more gives the range.
"$ballast" make-scans --out seeds --count 1 --seed 18446744073709551615 --triangles 200 > /dev/null
expect_bad "--seed: expected an integer from 0 to 18446744073709551615" make-scans --out o_ms --seed 18446744073709551616
expect_bad "--seed: expected an integer from 0 to 18446744073709551615" generate --count 1 --seed -1 --out o_gen
# --max-faces 4294967336 wrapped to 40 through an int.
expect_bad "--max-faces: expected an integer from 4 to 1000" convert cube.off --out o_c --max-faces 4294967336
# A trailing unknown option said "missing value".
expect_bad "unknown option --bogus" info cube.off --bogus
expect_bad "unknown option --bogus" stats cube.off --bogus --out o_st
expect_bad "--out: missing value" stats cube.off --out
expect_bad "--out: missing value" convert cube.off --out --quiet
echo "robustness: ok"
