#!/usr/bin/env bash
# End-to-end: a tiny main job (two bundled scans: convert, stats, generate --match on a small budget,
# compare), then `ballast report-index`: the index links every stage's outputs, shows their figures as
# the stages' JSON files hold them, shows missing stages as "not run", flags stale ones, and refuses bad
# input with one line. The page is rendered in headless Chromium.
# Usage: bash report_index.sh <path-to-ballast> <source-dir>
. "$(dirname "$0")/lib/preamble.sh"
source "$(dirname "$0")/lib/resources.sh"
need_program gnuplot_bin gnuplot-nox gnuplot || test_done  # the pipeline's `ballast compare` plots with it

grep -q '^  report-index' <<<"$("$ballast" --help)" || fail "--help lists report-index"
grep -q 'usage: ballast report-index DIR' <<<"$("$ballast" report-index --help)" || fail "report-index --help"

out=$tmp/out
mkdir -p "$out/logs"
# The first two bundled scans, whatever their names (scripts/make-bundled-scans.sh names them).
two_scans=()
for i in 000 001; do two_scans+=("$(ls "$src"/scans/synth_${i}_* | grep -v '\.truth\.json$')"); done
"$ballast" convert "${two_scans[@]}" --html \
  --out "$out/convert" >"$out/logs/convert.log" 2>&1 || fail "convert: $(tail -1 "$out/logs/convert.log")"
"$ballast" stats "$out/convert/shapes.shapes.json" --out "$out/stats" >/dev/null 2>&1 || fail "stats"
"$ballast" generate --count 30 --grading 22/32 --form equant --seed 1 --match "$out/convert/shapes.shapes.json" \
  --match-evaluations 6 --out "$out/generated" >"$out/logs/generate.log" 2>&1 || fail "generate --match"
"$ballast" compare "$out/convert/shapes.shapes.json" "$out/generated/rocks.shapes.json" --out "$out/compare" \
  >/dev/null 2>&1 || fail "compare"
rm -rf "$out/hummel"  # the Hummel stage is not part of this test's pipeline: it must show as "not run"
printf 'convert 1.5\nstats 0.25\ngenerate 12.0\ncompare 2.0\n' >"$tmp/times.txt"

msg=$("$ballast" report-index "$out" --times "$tmp/times.txt")
grep -q "wrote $out/index.html: 4 of 7 stages (convert, stats, generate, compare); not run: hummel, calibrate, diagnose" <<<"$msg" \
  || fail "summary line: $msg"
html=$out/index.html
[ -s "$html" ] || fail "no index.html"
ls "$out" | grep -q '\.tmp-' && fail "temporary file left behind"

# Links to every stage's outputs (relative, so the folder can be moved), and to the console logs.
for href in convert/index.html convert/convert.json convert/shapes.shapes.json stats/summary.json stats/shapes.csv \
            generated/rocks.shapes.json compare/report.html compare/compare.json logs/convert.log logs/generate.log; do
  grep -q "href=\"$href\"" "$html" || fail "index does not link $href"
  [ -e "$out/$href" ] || fail "linked $href does not exist"
done
grep -q 'href="hummel/report.html"' "$html" && fail "links a Hummel report that does not exist"
# Offline: nothing fetched from elsewhere.
grep -Eq '(src|href)="(https?:)?//' "$html" && fail "index refers to an external resource"

# The figures, as the stages' files hold them.
python3 - "$out" <<'EOT' || fail "figures in the index"
import json, re, sys, html as h
d = sys.argv[1]
page = open(d + "/index.html", encoding="utf-8").read()
text = re.sub(r"</?(b|code|a|span)\b[^>]*>", "", page)  # inline markup: no gap
text = re.sub(r"<[^>]+>", " ", text)
text = re.sub(r"\s+", " ", h.unescape(text))
def need(s, what):
    assert s in text, f"{what}: '{s}' not in the index"
c = json.load(open(d + "/convert/convert.json"))
need(f"{c['converted']} of {c['converted'] + c['failed']} scans converted", "convert count")
recs = [r for r in c["records"] if "error" not in r]
hs = sorted(100 * r["hausdorff_rel"] for r in recs)
need("Hausdorff distance, %% r_eq (median / max) %.2f / %.2f" % ((hs[0] + hs[1]) / 2, hs[-1]), "Hausdorff median / max")
for r in recs:
    need(r["name"], "per-scan row")
s = json.load(open(d + "/stats/summary.json"))
need("%d rocks; mean faces %.3g (filtered)" % (s["rocks"], s["statistics"]["faces_filtered"]["mean"]), "stats headline")
need("sphericity %.3f" % s["statistics"]["sphericity"]["mean"], "stats sphericity")
g = json.load(open(d + "/generated/rocks.shapes.json"))["provenance"]
m = g["match"]
need("%d rocks" % g["result"]["accepted"], "generated count")
need("match distance %.2f → %.2f, check %.2f → %.2f" % (m["total_before"], m["total_after"],
     m["check"]["total_before"], m["check"]["total_after"]), "match distances")
need("%d evaluations of %d rocks" % (m["evaluations"], m["rocks_per_evaluation"]), "match budget")
need("hard-core %.3f" % m["settings_after"]["hard_core_ratio"], "settings found")
for k, v in m["distance_after"].items():
    need("%s %.3f %.3f" % (k, m["distance_before"][k], v), "per-statistic distance " + k)
cmp = json.load(open(d + "/compare/compare.json"))
n_diff = sum(x["differs"] for x in cmp["statistics"])
free = [x for x in cmp["statistics"] if x["unit"] in ("1", "deg")]
need("%d of %d statistics differ (scale-free: %d of %d)" % (n_diff, len(cmp["statistics"]),
     sum(x["differs"] for x in free), len(free)), "compare verdict counts")
# The statistics the match targets, named by its record, come first; the others that differ follow,
# scale-free first, each with its KS distance; the page never says the matching failed when they agree.
by = {x["name"]: x for x in cmp["statistics"]}
targets = list(m["targets_in_compare"].values())
t_diff = [t for t in targets if by[t]["differs"]]
others = [x for x in cmp["statistics"] if x["differs"] and x["name"] not in targets]
if t_diff:
    need("%d of the %d targeted statistics differ" % (len(t_diff), len(targets)), "targeted headline")
else:
    need("matched on the %d targeted statistics (none differs at α = 0.05)" % len(targets), "targeted headline")
need("%d other%s differ" % (len(others), "" if len(others) == 1 else "s"), "others headline")
need("targeted by the match (generate --match) %d of %d agree" % (len(targets) - len(t_diff), len(targets)), "targeted count")
sec = text[text.index("The statistics the match targets"):]
for t in targets:
    need(by[t]["label"], "targeted row " + t)
if others:
    sec = text[text.index("Other statistics that differ, scale-free first"):text.index("The seed paper's check")]
    pos = []
    for x in others:
        row = "%s%s" % (x["label"], "" if x["unit"] in ("1",) else "")
        assert x["label"] in sec, "other row " + x["name"]
        assert ("%.3f" % x["ks"]["d"]) in sec, "KS D of " + x["name"]
        pos.append((sec.index(x["label"] + " ") if (x["label"] + " ") in sec else sec.index(x["label"]), x["unit"] in ("1", "deg")))
    pos.sort()
    flags = [free for _, free in pos]
    assert flags == sorted(flags, reverse=True), "scale-free statistics are not listed first"
assert "match failed" not in text and "matching failed" not in text
for name in cmp["seed_table"]:
    st = next(x for x in cmp["statistics"] if x["name"] == name)
    need(st["verdict"], "seed table verdict " + name)
need("not run: hummel/summary.json is absent", "hummel not run")
need("not run: calibrate/calibration.json is absent", "calibrate not run")
need("not run: diagnose/diagnosis.json is absent", "diagnose not run")
need("generate 12.0", "times table")
need("total 15.8", "times total")
EOT

# A missing stage is "not run", the others are still shown; a stale one is flagged.
rm -rf "$out/compare"
touch -d '2000-01-01' "$out/stats/summary.json"
msg=$("$ballast" report-index "$out") || fail "report-index with compare removed"
grep -q '3 of 7 stages (convert, stats, generate); not run: compare, hummel, calibrate, diagnose' <<<"$msg" || fail "summary line: $msg"
grep -q 'not run</b>: compare/compare.json is absent' "$out/index.html" || fail "compare not shown as not run"
grep -q 'href="generated/rocks.shapes.json"' "$out/index.html" || fail "generate no longer linked"
grep -q 'older than the output of convert' "$out/index.html" || fail "stale stats not flagged"

# A Hummel summary is read for its figures (peak force, breaks) and its report linked.
mkdir -p "$out/hummel"
cat >"$out/hummel/summary.json" <<'EOT'
{"tool": "ballast hummel", "filling": {"rocks_in_sample": 180, "rounds": 3},
 "series": [{"peak_force_target_N": 30000, "peak_force_N": 30512.0, "breaks": 7, "max_displacement_m": 0.00412,
             "permanent_displacement_m": 0.0021, "rocks_before": 180, "rocks_after": 187, "wall_s": 14.2},
            {"peak_force_target_N": 60000, "peak_force_N": 60040.0, "breaks": 19, "max_displacement_m": 0.00633,
             "permanent_displacement_m": 0.0035, "rocks_before": 187, "rocks_after": 206, "wall_s": 19.9}]}
EOT
echo '<!DOCTYPE html><title>x</title>' >"$out/hummel/report.html"
"$ballast" report-index "$out" >/dev/null || fail "report-index with a Hummel summary"
grep -q 'to 30 kN: peak force 30.5 kN, 7 breaks; to 60 kN: peak force 60.0 kN, 19 breaks' "$out/index.html" \
  || fail "Hummel figures"
grep -q '<td>filling.rocks_in_sample</td><td>180</td>' "$out/index.html" || fail "Hummel filling figures"
grep -q 'href="hummel/report.html"' "$out/index.html" || fail "Hummel report not linked"
# A record without a name the writer always writes is not taken for a Hummel summary.
cp "$out/hummel/summary.json" "$tmp/hummel_summary.json"
sed -i 's/"rocks_after": 187, //' "$out/hummel/summary.json"
set +e; emsg=$("$ballast" report-index "$out" 2>&1 >/dev/null); rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "hummel/summary.json: missing 'rocks_after'" <<<"$emsg" || fail "incomplete Hummel record: $rc $emsg"
cp "$tmp/hummel_summary.json" "$out/hummel/summary.json"

# Calibration and diagnosis cards: the best fit per parameter, chi2/dof, the verdict, the misfits, the
# report linked relative to diagnose/.
mkdir -p "$out/calibrate" "$out/diagnose"
cat >"$out/calibrate/calibration.json" <<'EOT'
{"best": {"young_modulus_Pa": {"value": 2.1e10, "lo95": 1.8e10, "hi95": 2.5e10, "determined": true},
          "friction": {"value": 0.52, "lo95": 0.2, "hi95": 0.9, "determined": false}},
 "chi2_per_dof": 1.13}
EOT
cat >"$out/diagnose/diagnosis.json" <<'EOT'
{"verdict": "concealed effect found", "mechanism": "rolling resistance", "misfit_before": 4.2,
 "misfit_after": 1.05, "report": "report.html"}
EOT
echo '<!DOCTYPE html><title>x</title>' >"$out/diagnose/report.html"
msg=$("$ballast" report-index "$out") || fail "report-index with calibration and diagnosis"
grep -q '6 of 7 stages (convert, stats, generate, hummel, calibrate, diagnose); not run: compare' <<<"$msg" \
  || fail "summary line: $msg"
grep -q '2 parameters, 1 determined; χ²/dof 1.13' "$out/index.html" || fail "calibration headline"
grep -q '<td>young_modulus_Pa</td><td class="num">2.1e+10</td><td class="num">1.8e+10 – 2.5e+10</td><td>yes</td>' "$out/index.html" \
  || fail "calibration row"
grep -q 'verdict: concealed effect found (rolling resistance); misfit 4.2 → 1.05' "$out/index.html" || fail "diagnosis headline"
grep -q 'href="diagnose/report.html"' "$out/index.html" || fail "diagnosis report not linked"
echo '{"best": [1, 2]}' >"$out/calibrate/calibration.json"
set +e; emsg=$("$ballast" report-index "$out" 2>&1 >/dev/null); rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "calibration.json: 'best' is not an object" <<<"$emsg" || fail "bad calibration: $rc $emsg"
echo '{"verdict": "none", "mechanism": null, "misfit_before": 0.5, "misfit_after": 0.5, "report": "/etc/passwd"}' >"$out/diagnose/diagnosis.json"
rm "$out/calibrate/calibration.json"
set +e; emsg=$("$ballast" report-index "$out" 2>&1 >/dev/null); rc=$?; set -e
[ "$rc" -eq 2 ] && grep -q "diagnosis.json: 'report' must be a path relative to diagnose/" <<<"$emsg" || fail "bad report path: $rc $emsg"
rm -rf "$out/calibrate" "$out/diagnose"

expect_error() {  # expected-code pattern command...
  local code=$1 pattern=$2; shift 2
  set +e; msg=$("$@" 2>&1 >/dev/null); rc=$?; set -e
  [ "$rc" -eq "$code" ] || fail "exit $rc (wanted $code) for: $*"
  [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "not one line: $msg"
  grep -q -- "$pattern" <<<"$msg" || fail "message '$msg' lacks '$pattern'"
}
expect_error 2 "expected one DIR" "$ballast" report-index
expect_error 2 "expected one DIR" "$ballast" report-index "$out" "$out"
expect_error 2 "not a directory" "$ballast" report-index "$tmp/missing"
mkdir "$tmp/empty"
expect_error 2 "holds none of convert/convert.json" "$ballast" report-index "$tmp/empty"
[ ! -e "$tmp/empty/index.html" ] || fail "index written for an empty folder"
cp "$out/index.html" "$tmp/index.before"
echo '{"format": "ballast-stats-summary", "rocks": ' >"$out/stats/summary.json"
expect_error 2 "stats/summary.json: not valid JSON" "$ballast" report-index "$out"
echo '{"format": "ballast-stats-summary", "rocks": "two", "statistics": {}}' >"$out/stats/summary.json"
expect_error 2 "stats/summary.json: 'rocks' is not a number" "$ballast" report-index "$out"
echo '{"format": "ballast-compare"}' >"$out/stats/summary.json"
expect_error 2 "stats/summary.json: not a ballast stats summary" "$ballast" report-index "$out"
cmp -s "$out/index.html" "$tmp/index.before" || fail "a refused run changed index.html"
"$ballast" stats "$out/convert/shapes.shapes.json" --out "$out/stats" >/dev/null 2>&1
echo 'convert fast' >"$tmp/bad-times.txt"
expect_error 2 "--times: .*line 1" "$ballast" report-index "$out" --times "$tmp/bad-times.txt"
expect_error 2 "--times: cannot open" "$ballast" report-index "$out" --times "$tmp/none.txt"
expect_error 2 "unknown option" "$ballast" report-index "$out" --bogus 1

# The page in headless Chromium: loads, no script errors.
if need_program chromium_bin chromium chromium chromium-browser; then
  flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
         --disable-component-update --disable-sync --user-data-dir="$tmp/chr")
  timeout 120 "$chromium_bin" "${flags[@]}" --dump-dom "file://$out/index.html" >"$tmp/dom.html" 2>"$tmp/chromium.log" \
    || fail "chromium --dump-dom failed: $(tail -3 "$tmp/chromium.log")"
  grep -q 'data-loaded="yes"' "$tmp/dom.html" || fail "index did not finish loading in chromium"
  grep -q 'data-js-errors="0"' "$tmp/dom.html" || fail "script errors in the index"
fi
echo "report-index: all checks passed"
test_done
