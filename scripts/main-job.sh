#!/usr/bin/env bash
# The README's first command: install what is missing, build, and run the main job on the bundled
# data. Today: convert the bundled synthetic scans (scans/) into convex polyhedra, write the picture
# page, and print the polyhedra's geometry. Results go to out/ (override with BALLAST_OUT).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${BALLAST_OUT:-$root/out}
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
ballast="$root/build/bin/ballast"
mkdir -p "$out"
"$ballast" convert "$root/scans" --out "$out/convert" --html
"$ballast" info "$out/convert/shapes.shapes.json"
echo "main job: polyhedra, convert.json and index.html (scan beside fit) are in $out/convert"
