#!/usr/bin/env bash
# The main job's comparison on the bundled scans (issue 19's bar): the stages of scripts/main-job.sh
# (convert scans/, generate --match with the job's budget, compare at the default alpha) find no
# difference on the statistics the match targets, named by the match record itself
# (provenance.match.targets_in_compare); the size statistics agree too (same grading).
# Usage: bash bundled_match.sh <path-to-ballast> <source-dir>
. "$(dirname "$0")/lib/preamble.sh"
source "$(dirname "$0")/lib/resources.sh"
need_program gnuplot_bin gnuplot-nox gnuplot || test_done  # `ballast compare` plots with it

"$ballast" convert "$src/scans" --out "$tmp/convert" >"$tmp/convert.log" 2>&1 || fail "convert: $(tail -1 "$tmp/convert.log")"
# The main job's generate stage, with its default budget (scripts/main-job.sh, BALLAST_MATCH_EVALUATIONS).
"$ballast" generate --count 200 --grading 22/32 --form equant --seed 1 --match "$tmp/convert/shapes.shapes.json" \
  --match-evaluations 120 --out "$tmp/generated" >"$tmp/generate.log" 2>&1 || fail "generate: $(tail -1 "$tmp/generate.log")"
"$ballast" compare "$tmp/convert/shapes.shapes.json" "$tmp/generated/rocks.shapes.json" --out "$tmp/compare" \
  >"$tmp/compare.log" 2>&1 || fail "compare: $(tail -1 "$tmp/compare.log")"

grep -q "^the 7 statistics B's match targets: none differs at alpha 0.05; [0-9]* others differ$" "$tmp/compare.log" \
  || fail "compare's console does not lead with the targeted statistics: $(grep 'match targets' "$tmp/compare.log")"
python3 - "$tmp" <<'EOT' || fail "the matched set differs from the bundled scans on a targeted statistic"
import json, sys
d = sys.argv[1]
match = json.load(open(d + "/generated/rocks.shapes.json"))["provenance"]["match"]
targets = list(match["targets_in_compare"].values())
assert len(targets) == 7, targets
cmp = json.load(open(d + "/compare/compare.json"))
assert cmp["alpha"] == 0.05, cmp["alpha"]
by = {s["name"]: s for s in cmp["statistics"]}
bad = [f"{n}: {by[n]['verdict']} (KS D {by[n]['ks']['d']:.3f})" for n in targets if by[n]["differs"]]
assert not bad, "; ".join(bad)
# Same grading, so the sizes agree as well; what differs is the as-built detail the filter removes.
for n in ["sieve_size_m", "r_eq_m", "volume_m3"]:
    assert not by[n]["differs"], (n, by[n]["verdict"])
print("targeted statistics agree:", ", ".join(f"{n} (KS D {by[n]['ks']['d']:.3f})" for n in targets))
print("others that differ:", ", ".join(s["name"] for s in cmp["statistics"] if s["differs"]) or "none")
EOT
echo "bundled match: all checks passed"
test_done
