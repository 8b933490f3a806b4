#!/usr/bin/env bash
# End-to-end, the small version of docs/diagnose.md's proof: `ballast diagnose` on the small device
# (60 mm sample, 60 rocks, 10 kN) with four recordings made by the full simulator on other packing
# seeds (201-204) with sensor noise, once with a press frame in series concealed (3e6 N/m, 3.3 mm at
# 10 kN, which the base stiffness partly absorbs) and once without (the negative control):
#   - concealed: the verdict names frame_compliance, its 95 % interval holds 3e6 and the misfit falls;
#   - control: no mechanism is named;
#   - both write diagnosis.json and report.html, every screened candidate with its score;
#   - the report's figures (the recordings over the seed bands) render in headless Chromium;
#   - mpirun -np 2 gives the control's diagnosis.json with the same numbers as the serial run;
#   - an unknown --candidates name is one line and exit 2.
. "$(dirname "$0")/lib/preamble.sh"
. "$src/tests/cli/lib/expect_bad.sh"
. "$src/tests/cli/lib/resources.sh"
. "$src/tests/cli/lib/mpi.sh"

make_case() {  # NAME EXTRA_TRUTH_LINE
  mkdir -p "$tmp/$1"
  { cat "$src/recordings/truth.toml"; echo "$2"; } > "$tmp/$1/truth.toml"
  for k in 1 2 3 4; do
    "$ballast" make-recording --config "$tmp/$1/truth.toml" --count 60 --peak-force 10kN --seed $((200 + k)) \
      --noise-seed $k --force-noise-N 15 --samples 1500 --out "$tmp/$1/rec$k.csv" > "$tmp/$1/make.log" ||
      fail "make-recording $1: $(cat "$tmp/$1/make.log")"
  done
  # recordings/calib.toml's calibration on these four recordings, packs shared by both cases.
  awk '/^\[\[recording\]\]/ {exit} {print}' "$src/recordings/calib.toml" > "$tmp/$1/calib.toml"
  sed -i "s|^\[calibration\]|[calibration]\npack_cache = \"$tmp/packs\"|" "$tmp/$1/calib.toml"
  for k in 1 2 3 4; do printf '[[recording]]\nfile = "rec%d.csv"\npeak_force_N = 10000\n\n' $k >> "$tmp/$1/calib.toml"; done
  sed -n '/^\[\[parameter\]\]/,$p' "$src/recordings/calib.toml" >> "$tmp/$1/calib.toml"
}
json() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }

make_case frame "frame_stiffness_N_m = 3e6"
make_case control ""

for c in frame control; do
  "$ballast" diagnose --config "$tmp/$c/calib.toml" --out "$tmp/$c/dg" --candidates frame_compliance,contact_plasticity \
    --refits 1 > "$tmp/$c/dg.log" 2>&1 || fail "diagnose $c: $(tail -n 3 "$tmp/$c/dg.log")"
  for f in diagnosis.json report.html baseline/calibration.json; do [ -s "$tmp/$c/dg/$f" ] || fail "$c: missing $f"; done
  [ "$(json "$tmp/$c/dg/diagnosis.json" 'len(j["screening"])')" = 2 ] || fail "$c: expected two screened candidates"
  grep -q "^verdict: " "$tmp/$c/dg.log" || fail "$c: no verdict line"
done

j=$tmp/frame/dg/diagnosis.json
[ "$(json "$j" 'j["verdict"]')" = mechanism ] || fail "concealed frame: verdict $(json "$j" 'j["verdict"]'), expected mechanism"
[ "$(json "$j" 'j["mechanism"]')" = frame_compliance ] || fail "concealed frame: named $(json "$j" 'j["mechanism"]')"
python3 - "$j" <<'EOT' || fail "concealed frame: the answer's figures are off (above)"
import json, sys
j = json.load(open(sys.argv[1]))
k = [p for p in j["answer"]["parameters"] if p["key"] == "frame_stiffness_N_m"][0]
assert k["lo95"] <= 3e6 <= k["hi95"], k
assert j["misfit_after"] < j["misfit_before"], (j["misfit_before"], j["misfit_after"])
assert j["answer"]["chi2_drop"] > 2.71, j["answer"]["chi2_drop"]
# One peak load: the held-out checks are the two branches, for the baseline and the answer, each a
# real fit with the answer's three parameters.
for model, n in (("baseline", 2), ("answer", 3)):
    parts = j["held_out"][model]["parts"]
    assert [p["part"] for p in parts] == ["loading", "unloading"], parts
    assert all(p["ok"] and len(p["parameters"]) == n and p["features_held_out"] > 0 for p in parts), parts
EOT

j=$tmp/control/dg/diagnosis.json
[ "$(json "$j" 'j["verdict"]')" != mechanism ] || fail "control: a mechanism was named: $(json "$j" 'j["mechanism"]')"

# report-index reads the writers' calibration.json and diagnosis.json (the names they declare): its
# cards show the baseline's fit and the verdict.
mkdir -p "$tmp/idx"
ln -s "$tmp/frame/dg/baseline" "$tmp/idx/calibrate"
ln -s "$tmp/frame/dg" "$tmp/idx/diagnose"
"$ballast" report-index "$tmp/idx" > /dev/null || fail "report-index on a diagnosis"
python3 - "$tmp/frame/dg" "$tmp/idx/index.html" <<'EOT' || fail "report-index's calibration and diagnosis cards"
import json, sys
d = json.load(open(sys.argv[1] + "/diagnosis.json"))
c = json.load(open(sys.argv[1] + "/baseline/calibration.json"))
page = open(sys.argv[2]).read()
assert "verdict: mechanism (frame_compliance); misfit %.3g → %.3g" % (d["misfit_before"], d["misfit_after"]) in page
assert "%d parameters, " % len(c["best"]) in page and "χ²/dof %.3g" % c["chi2_per_dof"] in page
assert 'href="diagnose/report.html"' in page
EOT

# The report in headless Chromium: loaded, no script error, the seed-band figure present.
[ "$(json "$tmp/frame/dg/diagnosis.json" 'len(j["bands"])')" = 2 ] || fail "frame: expected the bands of the baseline and the answer"
if need_program chromium_bin chromium chromium chromium-browser; then
  timeout 120 "$chromium_bin" --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir="$tmp/chr" \
    --dump-dom "file://$tmp/frame/dg/report.html" > "$tmp/dom.html" 2> "$tmp/chromium.log" || fail "chromium: $(tail -3 "$tmp/chromium.log")"
  grep -q 'data-loaded="yes"' "$tmp/dom.html" || fail "the diagnosis report did not finish loading in chromium"
  grep -q 'data-js-errors="0"' "$tmp/dom.html" || fail "script errors in the diagnosis report"
  [ "$(grep -o '<svg' "$tmp/dom.html" | wc -l)" -ge 1 ] || fail "the diagnosis report has no figure"
fi

# MPI: the control again on two ranks (its packs are cached), the same numbers.
if need_program mpirun openmpi-bin mpirun; then
  mpirun_2 "$ballast" diagnose --config "$tmp/control/calib.toml" --out "$tmp/control/mpi" \
    --candidates frame_compliance,contact_plasticity --refits 1 > "$tmp/mpi.log" 2>&1 || fail "mpirun diagnose: $(tail -n 5 "$tmp/mpi.log")"
  python3 - "$tmp/control/dg/diagnosis.json" "$tmp/control/mpi/diagnosis.json" <<'EOT' || fail "mpirun -np 2 diagnose differs from the serial one (above)"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert b["timing"]["mpi_ranks"] == 2, b["timing"]
for x in (a, b):
    x.pop("timing")
for k in a:
    assert a[k] == b.get(k), (k, str(a[k])[:300], str(b.get(k))[:300])
EOT
fi

expect_bad "unknown candidate 'bogus'" diagnose --config "$tmp/frame/calib.toml" --out "$tmp/bad" --candidates bogus
[ ! -e "$tmp/bad" ] || fail "a refused diagnose left $tmp/bad"
echo "cli.diagnose: OK (frame: $(grep '^verdict' "$tmp/frame/dg.log"); control: $(grep '^verdict' "$tmp/control/dg.log"))"
test_done
