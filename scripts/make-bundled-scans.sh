#!/usr/bin/env bash
# Makes the bundled synthetic scans, scans/ (scans/README.md says what they are). The folder is this
# command's output and is never edited by hand; tests/cli/bundled_scans.sh checks that the committed
# files are what it makes, byte for byte.
# Usage: bash scripts/make-bundled-scans.sh [DIR]   (default: scans/ of this repository; the build's
# build/bin/ballast, or BALLAST=path/to/ballast). Old synth_* files in DIR are replaced; other files
# (README.md) are kept.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ballast=${BALLAST:-$root/build/bin/ballast}
out=${1:-$root/scans}
[ -x "$ballast" ] || { echo "make-bundled-scans: $ballast not found: build first (bash scripts/build.sh)" >&2; exit 2; }
mkdir -p "$out"
tmp=$(mktemp -d "$out/.make-scans.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
# 12 ballast-sized rocks of the Voronoi generator: sieve sizes 22-32 mm, half equant, a quarter flat, a
# quarter elongated, about 8 chipped corners each, faces below 1 % of the surface dropped; meshes of
# 5k-50k triangles with 0.2-1 % r_eq of noise, holes in every 4th, every 6th in millimetres.
"$ballast" make-scans --out "$tmp" --count 12 --seed 3 --rocks voronoi --grading 22/32 --form mix:2:1:1 \
  --chips 8 --chip-spread 0.5 >"$tmp/make-scans.log"
rm -f "$out"/synth_*
for f in "$tmp"/synth_*; do mv "$f" "$out/"; done
echo "make-bundled-scans: wrote $(ls "$out"/synth_*.truth.json | wc -l) scans with their truth files to $out"
