#!/usr/bin/env bash
# A/B of `ballast generate` between a past revision and this build (docs/benchmarks.md, rock generation):
# builds REV's `ballast` in a temporary folder, runs both on the same settings for each form, and
# prints how many rocks are identical (vertices and faces, bit for bit) and each side's rocks per
# second of CPU time (the whole command: generating, validating and writing the set).
#   bash scripts/ab-generate.sh REV [COUNT]      (COUNT rocks per form, default 5000)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
rev=${1:?usage: ab-generate.sh REV [COUNT]}
count=${2:-5000}
[[ $count =~ ^[1-9][0-9]*$ ]] || { echo "ab-generate: COUNT: expected a positive whole number, got '$count'" >&2; exit 2; }
git -C "$root" rev-parse --verify -q "$rev^{commit}" >/dev/null || { echo "ab-generate: $rev: not a revision of $root" >&2; exit 2; }
new=$root/build/bin/ballast
[ -x "$new" ] || { echo "ab-generate: build first (bash scripts/build.sh)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/src"
git -C "$root" archive "$rev" | tar -x -C "$tmp/src"
cmake -S "$tmp/src" -B "$tmp/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBALLAST_BENCHMARKS=OFF >/dev/null
cmake --build "$tmp/build" -j "${BALLAST_JOBS:-$(nproc)}" --target ballast >/dev/null
old=$tmp/build/bin/ballast
for form in equant mixed:0.3 flat; do
  for side in old new; do
    exe=$old
    [ $side = new ] && exe=$new
    python3 - "$tmp/$side.cpu" "$exe" generate --count "$count" --form "$form" --seed 7 --out "$tmp/$side" <<'EOT' >/dev/null
import resource, subprocess, sys
rc = subprocess.call(sys.argv[2:])
r = resource.getrusage(resource.RUSAGE_CHILDREN)
open(sys.argv[1], "w").write(repr(r.ru_utime + r.ru_stime))
sys.exit(rc)
EOT
  done
  python3 - "$tmp" "$form" "$count" "$rev" <<'EOT'
import json, sys
tmp, form, count, rev = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
rocks = {side: json.load(open(f"{tmp}/{side}/rocks.shapes.json"))["shapes"] for side in ("old", "new")}
same = sum(a["vertices"] == b["vertices"] and a["faces"] == b["faces"] for a, b in zip(rocks["old"], rocks["new"]))
rate = {side: count / float(open(f"{tmp}/{side}.cpu").read()) for side in ("old", "new")}
print(f"{form}: {same} of {count} rocks identical; rocks/s (CPU time of the command): "
      f"{rev} {rate['old']:.0f}, this build {rate['new']:.0f}")
EOT
done
