#!/usr/bin/env bash
# Hostile inputs across the commands, as a user who tries to break the tool would try them
# (docs/robustness.md, "The probe set"): every reader with damaged, huge, lying and special files;
# every size-like and numeric option with values no run can use; output folders that hold the inputs
# or are files. Each probe runs under a timeout and an address-space limit and is judged on what the
# README promises, not on its message's words:
#   - no crash (a signal, an exit code above 2), no hang (the timeout), no unbounded memory (the limit);
#   - a refusal is exit 1 or 2 with exactly one line on stderr (of at most 1200 bytes); a probe marked `refuse` must be refused;
#   - the inputs are byte for byte what they were, and a refused command leaves no output behind
#     (no folder or file at --out, no staging folder beside it).
#   bash scripts/probe-hostile.sh [OUT]      (BALLAST=path/to/ballast; default build/bin/ballast;
#                                             PROBE_SECTIONS="files configs options outputs", the default all)
# Prints one line per probe that fails a rule and a tally; OUT/probes.tsv has every probe (name,
# verdict, exit code, peak RSS in MB, seconds, stderr's first line). Exit 1 if any probe failed.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ballast=${BALLAST:-$root/build/bin/ballast}
[ -x "$ballast" ] || { echo "probe-hostile.sh: no executable at $ballast (build first, or set BALLAST)" >&2; exit 2; }
out=${1:-$(mktemp -d)}
mkdir -p "$out" && out=$(cd "$out" && pwd)
timeout_s=${PROBE_TIMEOUT:-30}
sections=" ${PROBE_SECTIONS:-files configs options outputs} "
section() { [[ $sections == *" $1 "* ]]; }
memory_limit_mb=${PROBE_MEMORY_MB:-4096}
w=$(mktemp -d)
trap 'rm -rf "$w"' EXIT
cd "$w"
mkdir in o
tsv=$out/probes.tsv
printf 'probe\tverdict\texit\trss_mb\tseconds\tstderr\n' > "$tsv"
failed=0 total=0

# --- valid inputs, the material every probe damages -------------------------------------------
printf 'OFF\n8 6 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n' > in/cube.off
printf '4 0 4 6 2\n4 1 3 7 5\n4 0 1 5 4\n4 2 6 7 3\n4 0 2 3 1\n4 4 5 7 6\n' >> in/cube.off
"$ballast" generate --count 3 --grading 8/11 --seed 3 --out g > /dev/null || { echo "probe-hostile.sh: generate failed" >&2; exit 1; }
cp g/rocks.shapes.json in/rocks.shapes.json
"$ballast" export in/rocks.shapes.json in/rocks.txt > /dev/null || exit 1
"$ballast" generate --count 1 --grading 8/11 --seed 4 --out g1 > /dev/null || exit 1
for e in stl obj; do "$ballast" export g1/rocks.shapes.json "in/rock.$e" > /dev/null || exit 1; done
"$ballast" make-scans --count 1 --seed 5 --format ply --out s_ply > /dev/null || exit 1
cp "$(ls s_ply/*.ply | head -n 1)" in/scan.ply
# Point clouds: 600 points on the faces of a 30 mm box, as XYZ text and as an ascii PCD.
awk 'BEGIN { srand(1); for (i = 0; i < 600; i++) { f = i % 6; u = 0.03 * rand(); v = 0.03 * rand(); a = (f % 2) * 0.03;
  if (f < 2) print a, u, v; else if (f < 4) print u, a, v; else print u, v, a } }' > in/scan.xyz
{ printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 600\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n'
  printf 'POINTS 600\nDATA ascii\n'; cat in/scan.xyz; } > in/scan.pcd
for f in scan.xyz scan.pcd; do "$ballast" info "in/$f" > /dev/null 2>&1 || "$ballast" convert "in/$f" --out "cv_${f#scan.}" > /dev/null ||
  { echo "probe-hostile.sh: the valid $f is not read" >&2; exit 1; }; done
. "$root/tests/cli/lib/floor_scene.sh"
floor_scene in/scene.toml rocks.shapes.json "" ""
sed -i 's/^steps = 2000/steps = 300/' in/scene.toml
(cd in && "$ballast" simulate scene.toml --out ../sim > /dev/null) || { echo "probe-hostile.sh: simulate failed" >&2; exit 1; }
cp "$(ls sim/checkpoint*.bin | head -n 1)" in/restart.bin  # (not checkpoint.bin: simulate --out in writes its own)
cp "$root/recordings/lab_10kN_sample1.csv" in/rec.csv
awk '/^\[\[recording\]\]/ {exit} {print}' "$root/recordings/calib.toml" > in/calib.toml
printf '[[recording]]\nfile = "rec.csv"\n\n' >> in/calib.toml
sed -n '/^\[\[parameter\]\]/,$p' "$root/recordings/calib.toml" >> in/calib.toml
printf '[hummel]\ncount = 60\n' > in/hummel.toml
# The inputs' checksums: a command may write beside its inputs (never over them).
inputs_sum() { (cd in && find . -type f | sort > "$w/listing.$1" && xargs -d '\n' md5sum < "$w/listing.$1") 2> /dev/null; }

# --- the judge --------------------------------------------------------------------------------
# probe NAME EXPECT OUTPATH -- ARGS...: EXPECT is `refuse` (must fail, one line) or `any` (either a
# success or a one-line refusal); OUTPATH is what --out names (checked after a refusal), or -.
probe() {
  local name=$1 expect=$2 outpath=$3; shift 4
  total=$((total + 1))
  local before after code rss secs err lines verdict="ok" why=""
  before=$(inputs_sum before)
  local t0=$(date +%s.%N)
  timeout -k 5 "$timeout_s" prlimit --as=$((memory_limit_mb * 1024 * 1024)) -- \
    /usr/bin/time -f '%M' -o "$w/rss" "$ballast" "$@" > "$w/stdout" 2> "$w/stderr" < /dev/null
  code=$?
  secs=$(echo "$(date +%s.%N) - $t0" | bc)
  rss=$(tail -n 1 "$w/rss" 2> /dev/null | grep -E '^[0-9]+$' || echo 0)
  err=$(grep -v '^notice:' "$w/stderr")
  lines=$(printf '%s' "$err" | grep -c '')
  after=$( (cd in && xargs -d '\n' md5sum < "$w/listing.before") 2> /dev/null)
  if { [ $code -eq 124 ] || [ $code -eq 137 ]; } && [ "$expect" = any ]; then verdict="ok: still working at the timeout (accepted)"
  elif [ $code -eq 124 ] || [ $code -eq 137 ]; then verdict=FAIL why="hang: no end within ${timeout_s} s"
  elif grep -q '^Command terminated by signal' "$w/rss" 2> /dev/null || [ $code -gt 2 ]; then
    verdict=FAIL why="crash: exit $code"
  elif [ "$before" != "$after" ]; then verdict=FAIL why="an input changed"
  elif [ $code -ne 0 ] && [ "$lines" -ne 1 ] && ! { [ $# -eq 0 ] && [ $code -eq 2 ]; }; then
    verdict=FAIL why="$lines lines on stderr for a refusal"  # (with no command at all: the usage, exit 2)
  elif [ $code -eq 0 ] && [ "$expect" = refuse ]; then verdict=FAIL why="accepted (exit 0), expected a refusal"
  elif [ $code -ne 0 ] && [ "$outpath" != - ] && [ -e "$outpath" ] && [ -n "$(ls -A "$outpath" 2> /dev/null)" ] &&
    ! { [ "$1" = convert ] && [ $code -eq 1 ] && [ "$(ls -A "$outpath")" = convert.json ]; }; then
    # (convert is a batch: exit 1 with convert.json naming each scan that failed is its whole output set)
    verdict=FAIL why="a refused command left output in $outpath"
  elif [ $code -ne 0 ] && [ -n "$(ls -A o | grep '^\.')" ]; then verdict=FAIL why="a staging folder was left: $(ls -A o | grep '^\.' | head -n 1)"
  fi
  [ $((rss / 1024)) -lt "$memory_limit_mb" ] || { verdict=FAIL why="memory: ${rss} kB"; }
  [ "$verdict" = FAIL ] || [ "$(printf '%s' "$err" | head -n 1 | wc -c)" -le 1200 ] || { verdict=FAIL why="a message of $(printf '%s' "$err" | head -n 1 | wc -c) bytes"; }
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$verdict${why:+: $why}" "$code" $((rss / 1024)) "$secs" "$(printf '%s' "$err" | head -n 1 | tr '\t' ' ' | cut -c 1-400)" >> "$tsv"
  if [ "$verdict" = FAIL ]; then
    failed=$((failed + 1))
    echo "FAIL $name: $why ($*): $(printf '%s' "$err" | head -n 2 | tr '\n' '|' | cut -c 1-400)"
  fi
  rm -rf o/* o/.[!.]* 2> /dev/null
}

# --- damaged files ----------------------------------------------------------------------------
# first_number FILE REGEX REPLACEMENT: the first match outside '#' lines replaced.
first_number() {
  LC_ALL=C awk -v re="$2" -v rep="$3" '!done && !/^#/ && match($0, re) { $0 = substr($0, 1, RSTART - 1) rep substr($0, RSTART + RLENGTH); done = 1 } { print }' "$1"
}
# damage KIND SRC DST: one way of breaking a valid file.
damage() {
  local kind=$1 src=$2 dst=$3 n k
  n=$(stat -c %s "$src")
  case $kind in
    empty) : > "$dst" ;;
    one_byte) printf 'x' > "$dst" ;;
    random_binary) head -c 4096 /dev/urandom > "$dst" ;;
    random_text) head -c 3000 /dev/urandom | base64 > "$dst" ;;
    half) head -c $((n / 2)) "$src" > "$dst" ;;
    first_10_bytes) head -c 10 "$src" > "$dst" ;;
    all_but_last_byte) head -c $((n - 1)) "$src" > "$dst" ;;
    nul_in_middle) { head -c $((n / 2)) "$src"; printf '\0'; tail -c +$((n / 2 + 1)) "$src"; } > "$dst" ;;
    crlf) sed 's/$/\r/' "$src" > "$dst" ;;
    long_line) { head -c $((n / 2)) "$src"; head -c 20000000 /dev/zero | tr '\0' '7'; tail -c +$((n / 2 + 1)) "$src"; } > "$dst" ;;
    # The number kinds change the first number outside comment lines (a '#' line).
    number_nan) first_number "$src" '[0-9]+[.,][0-9]+' nan > "$dst" ;;
    number_inf) first_number "$src" '[0-9]+[.,][0-9]+' inf > "$dst" ;;
    number_1e400) first_number "$src" '[0-9]+[.,][0-9]+' 1e400 > "$dst" ;;
    number_1e300) sed '/^#/!s/[0-9]*\.[0-9][0-9]*/1e300/g' "$src" > "$dst" ;;
    all_numbers_zero) sed '/^#/!s/[0-9][0-9]*\.[0-9][0-9]*/0.0/g' "$src" > "$dst" ;;
    first_integer_huge) first_number "$src" '[0-9]+' 99999999999999 > "$dst" ;;
    first_integer_negative) first_number "$src" '[0-9]+' -1 > "$dst" ;;
    twice) cat "$src" "$src" > "$dst" ;;
    utf16_bom) { printf '\xff\xfe'; cat "$src"; } > "$dst" ;;
    bytes_flipped) cp "$src" "$dst"; for k in 1 2 3 4 5 6 7 8; do
        printf '\x5a' | dd of="$dst" bs=1 seek=$(((k * 7919) % n)) conv=notrunc status=none; done ;;
    lines_shuffled) awk 'NR % 2 == 0' "$src" > "$dst"; awk 'NR % 2 == 1' "$src" >> "$dst" ;;
    only_comments) printf '# nothing\n\n   \n# more\n' > "$dst" ;;
  esac
}
kinds="empty one_byte random_binary random_text half first_10_bytes all_but_last_byte nul_in_middle crlf long_line
  number_nan number_inf number_1e400 number_1e300 all_numbers_zero first_integer_huge first_integer_negative twice
  utf16_bom bytes_flipped lines_shuffled only_comments"

# special FILE-NAME: not a regular file at that name.
special_files() {  # EXT
  local e=$1
  mkdir -p "sp/dir.$e"; rm -f "sp/fifo.$e"; mkfifo "sp/fifo.$e"
  ln -sfn /dev/zero "sp/zero.$e"; ln -sfn /dev/urandom "sp/urandom.$e"; ln -sfn sp/nowhere "sp/dangling.$e"
  ln -sfn "loop2.$e" "sp/loop1.$e"; ln -sfn "loop1.$e" "sp/loop2.$e"
  echo "sp/dir.$e sp/fifo.$e sp/zero.$e sp/urandom.$e sp/dangling.$e sp/loop1.$e sp/missing.$e"
}
mkdir -p sp d

# Shape files: info, export, convert, stats.
section files && for f in cube.off rock.stl rock.obj rocks.txt rocks.shapes.json scan.ply scan.pcd scan.xyz; do
  ext=${f#*.}
  for k in $kinds; do
    damage "$k" "in/$f" "d/$k.$ext"
    cmp -s "in/$f" "d/$k.$ext" && continue  # (this kind leaves the file as it was)
    probe "info $f $k" any - -- info "d/$k.$ext"
    probe "convert $f $k" any o/c -- convert "d/$k.$ext" --out o/c
    case $ext in shapes.json | txt | off | obj | stl)
      probe "export $f $k" any o/e.off -- export "d/$k.$ext" o/e.off
      probe "stats $f $k" any o/s -- stats "d/$k.$ext" --out o/s ;;
    esac
  done
  for s in $(special_files "$ext"); do
    probe "info $f ${s#sp/}" refuse - -- info "$s"
    probe "convert $f ${s#sp/}" refuse o/c -- convert "$s" --out o/c
  done
done
rm -f d/*

# Scenes, configs, recordings, checkpoints.
section configs && for k in $kinds; do
  damage "$k" in/scene.toml "in/scene_$k.toml"  # (beside the scene: it names its rocks' file relative to itself)
  probe "simulate scene $k" any o/r -- simulate "in/scene_$k.toml" --out o/r --steps 50
  rm -f in/scene_$k.toml
  damage "$k" in/restart.bin "d/$k.bin"
  cmp -s in/restart.bin "d/$k.bin" ||
    probe "simulate --restart checkpoint $k" refuse o/r -- simulate in/scene.toml --restart "d/$k.bin" --out o/r
  damage "$k" in/calib.toml "in/calib_$k.toml"
  probe "calibrate calib.toml $k" any o/cal -- calibrate --config "in/calib_$k.toml" --out o/cal --threads 1
  rm -f "in/calib_$k.toml"
  damage "$k" in/rec.csv "in/rec_$k.csv"
  sed "s/rec\.csv/rec_$k.csv/" in/calib.toml > "in/calib_r$k.toml"
  probe "calibrate recording $k" any o/cal -- calibrate --config "in/calib_r$k.toml" --out o/cal --threads 1
  rm -f "in/rec_$k.csv" "in/calib_r$k.toml"
  damage "$k" in/hummel.toml "d/hummel_$k.toml"
  probe "hummel --config $k" any o/h -- hummel --config "d/hummel_$k.toml" --out o/h --seed 1 --peak-force 0kN
  probe "make-recording --config $k" any o/m.csv -- make-recording --config "d/hummel_$k.toml" --out o/m.csv --peak-force 0kN
  probe "crush-test --config $k" any o/ct -- crush-test --config "d/hummel_$k.toml" --out o/ct --kv 0
done
section configs && for s in $(special_files toml); do
  probe "simulate ${s#sp/}" refuse o/r -- simulate "$s" --out o/r
  probe "calibrate --config ${s#sp/}" refuse o/cal -- calibrate --config "$s" --out o/cal
  probe "hummel --config ${s#sp/}" refuse o/h -- hummel --config "$s" --out o/h
done
section configs && for s in $(special_files bin); do
  probe "simulate --restart ${s#sp/}" refuse o/r -- simulate in/scene.toml --restart "$s" --out o/r
done
section configs && for s in $(special_files csv); do
  sed "s|rec\.csv|$w/$s|" in/calib.toml > in/calib_sp.toml
  probe "calibrate recording ${s#sp/}" refuse o/cal -- calibrate --config in/calib_sp.toml --out o/cal
  rm -f in/calib_sp.toml
done
rm -f d/*

# --- options: values no run can use -------------------------------------------------------------
option_probes() {
bad_numbers="nan inf -inf abc 1e400 -1 1,5 5x 0x10 1e300 ''"
opt() {  # COMMAND OPTION OUTPATH ARGS-BEFORE...: every bad number for OPTION
  local cmd=$1 option=$2 outpath=$3; shift 3
  local v
  for v in $bad_numbers; do
    [ "$v" = "''" ] && v=
    [ "$v" = 1,5 ] && [ "$option" = --seeds ] && continue  # (a list of two seeds)
    # (a strength of 1e300 or a smallest fragment of 1e300 mm: a rock that cannot break, a run that ends)
    [ "$v" = 1e300 ] && { [ "$option" = --f0 ] || [ "$option" = --min-size ]; } && continue
    probe "$cmd $option '$v'" refuse "$outpath" -- "$cmd" "$@" "$option" "$v"
  done
  probe "$cmd $option (no value)" refuse "$outpath" -- "$cmd" "$@" "$option"
}
for o in --count --seed --chips --chip-spread --hard-core --mass --density --min-edge-ratio --min-face-fraction --match-evaluations; do
  opt generate $o o/g --out o/g --grading 22/32
done
for o in --count --seed --holes --triangles --min-crease --noise --r-eq-mm --regularise --chips --hard-core --min-face-fraction; do
  opt make-scans $o o/ms --out o/ms
done
for o in --angle --max-faces --min-face-fraction --tolerance; do opt convert $o o/c in/cube.off --out o/c; done
for o in --min-edge-ratio --min-face-fraction; do opt stats $o o/s in/rocks.shapes.json --out o/s; done
for o in --alpha --examples; do opt compare $o o/cmp in/rocks.shapes.json in/rocks.shapes.json --out o/cmp; done
for o in --steps --threads; do opt simulate $o o/r in/scene.toml --out o/r; done
for o in --damping --f0 --hold --index --kv --max-displacement --max-force --min-size --seed --speed; do opt crush-test $o o/ct --out o/ct; done
for o in --count --seed --speed --peak-force --seeds; do opt hummel $o o/h --out o/h; done
for o in --count --samples --seed --noise-seed --displacement-noise-mm --force-noise-N --peak-force; do
  opt make-recording $o o/m.csv --out o/m.csv
done
for o in --threads; do opt calibrate $o o/cal --config in/calib.toml --out o/cal; done
for o in --refits --threads; do opt diagnose $o o/dg --config in/calib.toml --out o/dg; done
for grading in 32/22 0/0 -1/5 a/b 22 22/32/45 1e400/1e401; do
  probe "generate --grading $grading" refuse o/g -- generate --count 3 --grading "$grading" --out o/g
done
for f in 'mix:2:1' 'mix:0:0:0' 'mix:-1:1:1' cube:: unknown ''; do
  probe "generate --form '$f'" refuse o/g -- generate --count 3 --grading 22/32 --form "$f" --out o/g
done
for p in 30 -30kN 0kN 30kN,abc 1e9kN 30MN nankN '' 30kN,,50kN; do
  probe "hummel --peak-force '$p'" refuse o/h -- hummel --peak-force "$p" --out o/h
done
for u in km inches '' MM; do
  probe "stats --units '$u'" refuse o/s -- stats in/rocks.shapes.json --units "$u" --out o/s
  probe "export --units '$u'" refuse o/e.off -- export in/rocks.shapes.json o/e.off --units "$u"
done
for c in info export convert generate make-scans stats compare simulate crush-test hummel make-recording calibrate diagnose report-index config-keys; do
  probe "$c --no-such-option" refuse - -- "$c" --no-such-option
  probe "$c --out then unknown" refuse o/x -- "$c" --out o/x --bogus 1
done
probe "no command" refuse - --
probe "unknown command" refuse - -- frobnicate
probe "diagnose --candidates unknown" refuse o/dg -- diagnose --config in/calib.toml --out o/dg --candidates frame_compliance,warp_drive
probe "diagnose --from missing" refuse o/dg -- diagnose --config in/calib.toml --out o/dg --from o/nowhere
probe "calibrate --resume missing" refuse o/cal -- calibrate --config in/calib.toml --out o/cal --resume o/nowhere
probe "report-index missing" refuse - -- report-index o/nowhere
}
section options && option_probes

# --- outputs: files, folders that hold the inputs, unwritable places ----------------------------
output_probes() {
for c in "convert in/cube.off" "generate --count 3 --grading 22/32" "make-scans --count 1" "stats in/rocks.shapes.json" \
  "compare in/rocks.shapes.json in/rocks.shapes.json" "simulate in/scene.toml" "crush-test" "hummel" "calibrate --config in/calib.toml" \
  "diagnose --config in/calib.toml"; do
  : > o/file
  # shellcheck disable=SC2086
  probe "${c%% *} --out an existing file" refuse - -- $c --out o/file
  : > o/file
  # shellcheck disable=SC2086
  probe "${c%% *} --out under a file" refuse - -- $c --out o/file/sub
  # shellcheck disable=SC2086
  probe "${c%% *} --out /proc/1/nope" refuse - -- $c --out /proc/1/nope
done
(cd in && find . -mindepth 1 | sort > "$w/originals")
for c in "convert in/cube.off" "stats in/rocks.shapes.json" "compare in/rocks.shapes.json in/rocks.shapes.json" \
  "simulate in/scene.toml" "calibrate --config in/calib.toml" "diagnose --config in/calib.toml"; do
  # A command may write beside its inputs (convert refuses a folder holding its scans); the inputs
  # must stay byte for byte what they were.
  # shellcheck disable=SC2086
  probe "${c%% *} --out the inputs' folder" any - -- $c --out in
  # What it wrote beside the inputs goes, so that the next command's outputs do not count as inputs.
  (cd in && find . -mindepth 1 | sort > "$w/now" && comm -13 "$w/originals" "$w/now" | xargs -r -d '\n' rm -rf)
done
probe "export onto its input" refuse - -- export in/cube.off in/cube.off
probe "export to a folder" refuse - -- export in/cube.off in
probe "export to /dev/full" refuse - -- export in/cube.off /dev/full
probe "make-recording --out a folder" refuse - -- make-recording --out in
}
section outputs && output_probes

echo "probe-hostile.sh: $total probes, $failed failed ($tsv)"
[ "$failed" -eq 0 ]
