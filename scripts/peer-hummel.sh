#!/usr/bin/env bash
# The Hummel test side by side with Yade 2023.02a on the same pack and parameters, on one plot.
# Needs Yade, installed by hand (`apt-get install yade`); never part of CI. Takes about two hours
# (docs/img/hummel_yade_vs_ballast.times.json: Yade's 42 500 steps in 7499 s; our side about 40 s).
#   bash scripts/peer-hummel.sh OUTDIR [YADE_RESULT_DIR]
# Loads ../shared/peers/pack_hummel_yade.txt (88 rocks Yade deposited) in Yade with
# `yade_hummel.py load` and with `ballast hummel --config sim/scenes/yade-peer-hummel.toml` (the
# script's parameters), then writes OUTDIR/hummel_yade_vs_ballast.svg and OUTDIR/times.json: each
# side's wall time of the loading (as each reports it) and the CPU time (user + system) and wall time
# of its whole process, with the ratios. With YADE_RESULT_DIR, an earlier Yade run (its
# force_displacement.csv, load.log and, if this script made it, process.json) is reused.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: peer-hummel.sh OUTDIR [YADE_RESULT_DIR]}
peers=$root/../shared/peers
ballast=$root/build/bin/ballast
[ -x "$ballast" ] || { echo "peer-hummel: build first (bash scripts/build.sh)" >&2; exit 2; }
[ -f "$peers/pack_hummel_yade.txt" ] || { echo "peer-hummel: $peers/pack_hummel_yade.txt not found" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "peer-hummel: gnuplot not found (apt-get install gnuplot-nox)" >&2; exit 2; }
mkdir -p "$out"
# timed JSON COMMAND...: runs COMMAND, then writes its process CPU time (user + system, its children
# included) and wall time to JSON; the exit code is COMMAND's.
timed() {
  python3 -c '
import json, resource, subprocess, sys, time
t0 = time.monotonic()
rc = subprocess.call(sys.argv[2:])
r = resource.getrusage(resource.RUSAGE_CHILDREN)
json.dump({"cpu_s": r.ru_utime + r.ru_stime, "wall_s": time.monotonic() - t0}, open(sys.argv[1], "w"))
sys.exit(rc)' "$@"
}
if [ -n "${2:-}" ]; then
  yade_dir=$2
else
  command -v yade >/dev/null || { echo "peer-hummel: yade not found (apt-get install yade)" >&2; exit 2; }
  yade_dir=$out/yade
  mkdir -p "$yade_dir"
  cp "$peers/pack_hummel_yade.txt" "$yade_dir/pack.txt"
  timed "$yade_dir/process.json" yade -n -x -j1 "$peers/yade_hummel.py" load "$yade_dir" 1 > "$yade_dir/load.log" 2>&1
fi
[ -s "$yade_dir/force_displacement.csv" ] || { echo "peer-hummel: no $yade_dir/force_displacement.csv" >&2; exit 1; }
OMP_NUM_THREADS=1 timed "$out/ballast_process.json" "$ballast" hummel --pack "$peers/pack_hummel_yade.txt" --config "$root/sim/scenes/yade-peer-hummel.toml" \
  --no-vtk --out "$out/ballast" > "$out/ballast.log"
python3 - "$yade_dir" "$out" <<'EOT'
import csv, json, os, re, sys
yade_dir, out = sys.argv[1], sys.argv[2]
peak = 30e3
def curve(path):
    rows = list(csv.DictReader(open(path)))
    d = [float(r["displacement_m"]) for r in rows]
    f = [float(r["force_N"]) for r in rows]
    seat = next(d[i] for i in range(len(d)) if f[i] >= 0.01 * peak)  # displacement from the seating load
    return [(1e3 * (x - seat), 1e-3 * y) for x, y in zip(d, f)]
for name, path in (("yade", yade_dir + "/force_displacement.csv"), ("ballast", out + "/ballast/peak_30kN/force_displacement.csv")):
    with open(out + "/" + name + ".dat", "w") as fo:
        fo.writelines("%.6g %.6g\n" % p for p in curve(path))
y = json.loads(re.search(r"^RESULT (.*)$", open(yade_dir + "/load.log").read(), re.M).group(1))
b = json.load(open(out + "/ballast/peak_30kN/summary.json"))["result"]
yp = json.load(open(yade_dir + "/process.json")) if os.path.exists(yade_dir + "/process.json") else None
bp = json.load(open(out + "/ballast_process.json"))
t = {"yade": {"load_wall_s": y["load_wall_s"], "steps": y["load_steps"], "steps_per_s": y["steps_per_s"],
              "particles_start": y["particles_start"], "particles_end": y["particles_end"],
              "process_cpu_s": yp and yp["cpu_s"], "process_wall_s": yp and yp["wall_s"]},
     "ballast": {"load_wall_s": b["wall_s"], "steps": b["steps"], "breaks": b["breaks"], "rocks_after": b["rocks_after"],
                 "threads": 1, "process_cpu_s": bp["cpu_s"], "process_wall_s": bp["wall_s"]},
     "wall_time_ratio_yade_over_ballast": y["load_wall_s"] / b["wall_s"],
     # None when the reused Yade run has no process.json (it was not made by this script).
     "cpu_time_ratio_yade_over_ballast": yp and yp["cpu_s"] / bp["cpu_s"]}
json.dump(t, open(out + "/times.json", "w"), indent=2)
print(json.dumps(t))
EOT
gnuplot <<EOT
set terminal svg size 720,420 font "sans,12"
set output "$out/hummel_yade_vs_ballast.svg"
set title "Hummel test, the same 88-rock pack and parameters (30 kN peak, crushing on)"
set xlabel "plate displacement from the seating load (mm)"
set ylabel "force on the plate (kN)"
set key top left
set grid
plot "$out/yade.dat" with lines lw 2 lc rgb "#d62728" title "Yade 2023.02a (Polyhedra)", \
     "$out/ballast.dat" with lines lw 2 lc rgb "#1f77b4" title "ballast hummel"
EOT
echo "peer-hummel: $out/hummel_yade_vs_ballast.svg"
