#!/usr/bin/env bash
# End-to-end, issue 17: hostile inputs to the DEM commands (simulate, crush-test, hummel). Each case is
# named after the behaviour it checks: bad input is one line and exit 2 before any work; a run that
# goes wrong (non-finite state, energy created or lost) stops with a checkpoint, says so in
# summary.json and exits 1; an output set appears whole or not at all.
# `timeout` only turns a regression into a failure instead of a hung test; nothing here is timed.
. "$(dirname "$0")/lib/preamble.sh"
source "$src/tests/cli/lib/expect_bad.sh"
cd "$tmp"

"$ballast" generate --count 4 --grading 8/11 --seed 3 --out rocks > /dev/null
source "$src/tests/cli/lib/floor_scene.sh"
scene() { floor_scene "$1" rocks/rocks.shapes.json "$2" "$3"; }
scene ok.toml "" ""

# --- scenes: values no run can use are refused with the line -----------------------------------
# velocity = [1e300,0,0] and gravity 1e300 ran to "finished" with inf in probes.csv and a NaN residual.
scene fast.toml "" "velocity = [1e300, 0.0, 0.0]"
expect_bad "fast.toml:31: bodies.velocity: expected a length of at most 10000 m/s" simulate fast.toml --out r_fast
[ ! -e r_fast ] || fail "a refused scene left its output folder"
scene heavy.toml "gravity = [0.0, 0.0, -1e300]" ""
expect_bad "heavy.toml:4: engine.gravity: expected a length of at most 10000 m/s^2" simulate heavy.toml --out r_heavy
scene spin.toml "" "angular_velocity = [0.0, 1e20, 0.0]"
expect_bad "bodies.angular_velocity: expected a length of at most" simulate spin.toml --out r_spin
# A wall too large to make solids of escaped the scene reader as a geometry error (found by fuzz_scene).
scene huge_wall.toml "" ""
sed -i 's/^size = 0.2/size = 4.7e103/' huge_wall.toml
expect_bad "huge_wall.toml:24: walls.size: expected at most 1e+06 m" simulate huge_wall.toml --out r_wall
# dt = 0.0 was taken as unset.
scene dt0.toml "dt = 0.0" ""
expect_bad "dt0.toml:4: engine.dt: expected a number > 0 s, got 0" simulate dt0.toml --out r_dt0
scene residual.toml "max_energy_residual = -1" ""
expect_bad "engine.max_energy_residual" simulate residual.toml --out r_res
# A folder as scene said "dir.toml:0: run.steps".
mkdir dir.toml
expect_bad "dir.toml: not a regular file (expected a TOML file)" simulate dir.toml --out r_dir
mkfifo fifo.toml
timeout 60 "$ballast" simulate fifo.toml --out r_fifo 2> err.txt && fail "a FIFO as scene ran"
grep -qF "fifo.toml: not a regular file" err.txt || fail "FIFO scene: $(cat err.txt)"

# --- restarts: never read a device or wait on a FIFO -------------------------------------------
# simulate --restart /dev/zero read until std::bad_alloc; a FIFO with no writer blocked for ever.
ln -s /dev/zero zero.bin
expect_bad "zero.bin: a character device" simulate ok.toml --out r_zero --restart zero.bin
mkfifo pipe.bin
set +e
msg=$(timeout 60 "$ballast" simulate ok.toml --out r_pipe --restart pipe.bin 2>&1 >/dev/null)
code=$?
set -e
[ $code -eq 2 ] || fail "restart from a FIFO: exit $code: $msg"
grep -qF "pipe.bin: a FIFO" <<<"$msg" || fail "restart from a FIFO: $msg"
expect_bad "missing.bin: No such file" simulate ok.toml --out r_missing --restart missing.bin
head -c 100000 /dev/urandom > noise.bin
expect_bad "not a ballast checkpoint" simulate ok.toml --out r_noise --restart noise.bin

# --- runs that go wrong stop, with a checkpoint, a notice and exit 1 ---------------------------
# velocity = [0,0,-300] tunnelled the rocks through the floor and exited 0 without a notice.
scene tunnel.toml "" "velocity = [0.0, 0.0, -300.0]"
set +e
timeout 120 "$ballast" simulate tunnel.toml --out r_tunnel > /dev/null 2> err.txt
code=$?
set -e
[ $code -eq 1 ] || fail "a tunnelling run: exit $code: $(cat err.txt)"
[ "$(wc -l < err.txt)" -eq 1 ] || fail "a tunnelling run: more than one line: $(cat err.txt)"
grep -qE "energy balance residual|kinetic energy" err.txt || fail "a tunnelling run: $(cat err.txt)"
[ -s r_tunnel/checkpoint.bin ] || fail "a stopped run left no checkpoint"
python3 - r_tunnel/summary.json <<'EOT' || fail "a stopped run's summary.json"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["status"].startswith("stopped: "), s["status"]
assert "energy" in s["status"], s["status"]
EOT
# The same scene with the check turned off runs to the end (the bound is what stops it).
scene tunnel_off.toml "max_energy_residual = 0
blowup_factor = 1e300" "velocity = [0.0, 0.0, -300.0]"
timeout 120 "$ballast" simulate tunnel_off.toml --out r_tunnel_off > /dev/null 2>&1 || fail "with max_energy_residual = 0 the run should finish"
# A run that keeps its balance is not stopped by the bound.
timeout 120 "$ballast" simulate ok.toml --out r_ok > /dev/null || fail "a sound scene stopped"

# --- output folders: checked before any work ---------------------------------------------------
# An existing file as --out was exit 1 and a raw filesystem error (hummel only after a 20 s fill).
touch afile
expect_bad "--out afile: exists and is not a folder" simulate ok.toml --out afile
expect_bad "--out afile: exists and is not a folder" crush-test --out afile
set +e
msg=$(timeout 20 "$ballast" hummel --count 30 --out afile 2>&1 >/dev/null)
code=$?
set -e
[ $code -eq 2 ] || fail "hummel --out afile: exit $code (a timeout, 124, means it filled first): $msg"
grep -qF -- "--out afile: exists and is not a folder" <<<"$msg" || fail "hummel --out afile: $msg"

# --- options: units, caps and exit codes -------------------------------------------------------
# hummel --peak-force 30 ran a 30 N test; 1e9kN loaded on and on.
expect_bad "give each force with its unit" hummel --peak-force 30 --out h_bare
expect_bad "peak" hummel --peak-force 1e9kN --out h_huge
[ ! -e h_huge ] || fail "a refused hummel run left its output folder"
# crush-test --kv 0 was exit 1.
expect_bad "--kv: expected a positive stiffness" crush-test --kv 0 --out c_kv
# Values a run cannot end with ran on for ever (scripts/probe-hostile.sh): a contact too stiff for any
# time step, a plate too slow, loading on to 1e19 mm.
expect_bad "kv: expected a positive normal volumetric stiffness of at most 1e15 N/m^3" crush-test --kv 1.8e19 --out c_kv
expect_bad "plate speed: expected a speed from 1e-4 to 10 m/s" crush-test --speed 1e-300 --out c_speed
expect_bad "max displacement: expected a length from 0 to 1 m" crush-test --max-displacement 1.8e19 --out c_disp
[ ! -e c_kv ] && [ ! -e c_speed ] && [ ! -e c_disp ] || fail "a refused crush test left its output folder"
expect_bad "plate_speed_m_s: expected a crosshead speed from 1e-4 to 10 m/s" hummel --speed 1e-300 --out h_speed
# --index without --shapes was silently ignored (probe-hostile.sh).
expect_bad "--index picks a rock of --shapes SET" crush-test --index -1 --out c_index
[ ! -e h_speed ] || fail "a refused Hummel test left its output folder"
expect_bad "--seed: expected an integer from 0 to 18446744073709551615" crush-test --seed -1 --out c_seed
expect_bad "--seed: expected an integer from 0 to 18446744073709551615" hummel --seed 18446744073709551616 --out h_seed

# --- output sets appear whole ------------------------------------------------------------------
# A crush test writes everything into a staging folder and moves it into place at the end: the folder
# holds the whole set and nothing is left beside it; a user's file in it is kept.
mkdir c_set
echo "notes" > c_set/notes.txt
timeout 300 "$ballast" crush-test --out c_set --no-vtk --no-plot --max-displacement 2 > /dev/null || fail "crush-test into c_set"
for f in summary.json notes.txt; do [ -s "c_set/$f" ] || fail "crush-test output set lacks $f"; done
[ -z "$(ls -A . | grep ballast-stage)" ] || fail "a staging folder was left: $(ls -A .)"
