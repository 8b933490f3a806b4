#!/usr/bin/env python3
"""RMS force difference between two Hummel loadings, as `ballast hummel --seeds` measures it.

    python3 scripts/compare-curves.py A/peak_30kN B/peak_30kN [more folders...]

Each folder holds a run's force_displacement.csv and summary.json. The loading branches are aligned
at the seating load (the force first reaching 1 % of the peak target), compared from there to the
shorter branch at 100 travels, forces interpolated linearly (sim/src/analysis/curves.cpp). With more
than two folders every pair is printed. Also prints each run's maximum and permanent plate travel,
breaks, steps and wall time.
"""
import bisect
import csv
import itertools
import json
import math
import os
import sys


def branch(folder):
    peak = json.load(open(os.path.join(folder, "summary.json")))["result"]["peak_force_target_N"]
    d, f, seat = [], [], None
    with open(os.path.join(folder, "force_displacement.csv")) as fh:
        for row in csv.DictReader(fh):
            if row["phase"] != "load":
                continue
            x = float(row["plate_displacement_m"] if "plate_displacement_m" in row else row["displacement_m"])
            F = float(row["force_N"])
            if seat is None and F >= 0.01 * peak:
                seat = x
            if seat is not None:
                d.append(x - seat)
                f.append(F)
    if len(d) < 2:
        sys.exit(f"compare-curves: {folder}: the loading branch never reaches the seating load")
    return d, f


def force_at(b, x):
    d, f = b
    i = bisect.bisect_left(d, x)
    if i == 0:
        return f[0]
    if i == len(d):
        return f[-1]
    t = (x - d[i - 1]) / max(d[i] - d[i - 1], 1e-300)
    return f[i - 1] + t * (f[i] - f[i - 1])


def rms(a, b, points=100):
    r = min(a[0][-1], b[0][-1])
    return math.sqrt(sum((force_at(a, r * j / (points - 1)) - force_at(b, r * j / (points - 1))) ** 2 for j in range(points)) / points), r


folders = sys.argv[1:]
if len(folders) < 2:
    sys.exit("usage: compare-curves.py RUN_FOLDER RUN_FOLDER [...]")
branches = {f: branch(f) for f in folders}
for f in folders:
    r = json.load(open(os.path.join(f, "summary.json")))["result"]
    print(f"{f}: max {r['max_displacement_m'] * 1e3:.2f} mm, permanent {r['permanent_displacement_m'] * 1e3:.2f} mm, "
          f"{r['breaks']} breaks, {r['steps']} steps, {r['wall_s']:.1f} s")
for a, b in itertools.combinations(folders, 2):
    e, r = rms(branches[a], branches[b])
    print(f"RMS force difference {a} vs {b}: {e / 1e3:.3f} kN over {r * 1e3:.1f} mm")
