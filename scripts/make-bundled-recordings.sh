#!/usr/bin/env bash
# Regenerates the bundled demonstration recordings in recordings/ (the main job's calibration input):
# two Hummel tests on the small device (60 mm sample, 60 rocks) with the hidden settings of
# recordings/truth.toml, on packing seeds 101 and 102 (the calibration uses 1-6), with sensor noise,
# 1500 samples, mm and kN, semicolons and decimal commas. Each *.truth.json beside them is the answer
# key. Usage: bash scripts/make-bundled-recordings.sh [path/to/ballast]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ballast=${1:-$root/build/bin/ballast}
cd "$root/recordings"
"$ballast" make-recording --config truth.toml --count 60 --peak-force 8kN --seed 101 --noise-seed 1 \
  --force-noise-N 15 --samples 1500 --out lab_8kN.csv
"$ballast" make-recording --config truth.toml --count 60 --peak-force 12kN --seed 102 --noise-seed 2 \
  --force-noise-N 15 --samples 1500 --out lab_12kN.csv
