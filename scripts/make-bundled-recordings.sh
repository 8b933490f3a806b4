#!/usr/bin/env bash
# Regenerates the bundled demonstration recordings in recordings/ (the main job's calibration input):
# six Hummel tests to 10 kN on the small device (60 mm sample, 60 rocks), as a lab tests six samples of
# one material, with the hidden settings of recordings/truth.toml, on packing seeds 101-106 (the
# calibration uses 1-6), with 15 N force noise, 1500 samples, mm and kN, semicolons and decimal commas.
# Each *.truth.json beside them is the answer key. Usage: bash scripts/make-bundled-recordings.sh [ballast]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ballast=${1:-$root/build/bin/ballast}
cd "$root/recordings"
rm -f lab_*.csv lab_*.truth.json
for k in 1 2 3 4 5 6; do
  "$ballast" make-recording --config truth.toml --count 60 --peak-force 10kN --seed $((100 + k)) --noise-seed $k \
    --force-noise-N 15 --samples 1500 --out "lab_10kN_sample$k.csv"
done
