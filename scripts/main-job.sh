#!/usr/bin/env bash
# The README's first command: install what is missing, build, and run the main job on the bundled
# data. Today: convert the bundled synthetic scans into convex polyhedra and print their geometry.
# Results go to out/ (override with BALLAST_OUT).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${BALLAST_OUT:-$root/out}
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
ballast="$root/build/bin/ballast"
mkdir -p "$out"
if "$ballast" --help | grep -q '^  convert'; then
  "$ballast" convert "$root/scans" --out "$out/convert"
  "$ballast" info "$out/convert/shapes.shapes.json"
  echo "main job: converted scans and their polyhedra are in $out/convert"
else
  # Until scan conversion lands, show the kernel on the peer pack shipped beside the project.
  "$ballast" info "$root/../shared/peers/pack_hummel_yade.txt"
fi
