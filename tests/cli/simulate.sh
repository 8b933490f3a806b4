#!/usr/bin/env bash
# End-to-end: `ballast simulate` runs a scene of generated rocks settling in a box of plane walls,
# writes its outputs, restarts bit for bit from a checkpoint, and refuses bad scenes in one line.
. "$(dirname "$0")/lib/preamble.sh"

grep -q 'usage: ballast simulate' <<<"$("$ballast" simulate --help)" || fail "simulate --help"
"$ballast" generate --count 18 --grading 8/11 --seed 3 --out "$tmp/rocks" >/dev/null

write_scene() {  # $1 file, $2 extra text appended to [engine]
  cat > "$1" <<EOT
[engine]
damping = 0.5
threads = 1
$2
[run]
steps = 3000
[output]
probe_every = 250
vtk_every = 1500
[[material]]
name = "rock"
kv = 2e9
ks = 2e5
[[material]]
name = "steel"
kv = 2e9
ks = 2e5
crushable = false
[[walls]]
type = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
size = 0.1
[[walls]]
type = "plane"
material = "steel"
point = [-0.03, 0.0, 0.05]
normal = [1.0, 0.0, 0.0]
size = 0.1
[[walls]]
type = "plane"
material = "steel"
point = [0.03, 0.0, 0.05]
normal = [-1.0, 0.0, 0.0]
size = 0.1
[[walls]]
type = "plane"
material = "steel"
point = [0.0, -0.03, 0.05]
normal = [0.0, 1.0, 0.0]
size = 0.1
[[walls]]
type = "plane"
material = "steel"
point = [0.0, 0.03, 0.05]
normal = [0.0, -1.0, 0.0]
size = 0.1
[[bodies]]
file = "$tmp/rocks/rocks.shapes.json"
material = "rock"
lattice_spacing = 0.016
lattice_origin = [-0.016, -0.016, 0.012]
lattice_columns = [3, 3]
EOT
}
write_scene "$tmp/box.toml" ""
out=$("$ballast" simulate "$tmp/box.toml" --out "$tmp/run")
grep -q '18 particles, 3000 steps' <<<"$out" || fail "summary line: $out"
for f in summary.json probes.csv checkpoint.bin vtk/bodies.pvd vtk/contacts.pvd vtk/walls.vtp; do
  [ -s "$tmp/run/$f" ] || fail "missing $f"
done
[ "$(ls "$tmp/run/vtk" | grep -c '^bodies_.*\.vtp$')" -eq 3 ] || fail "expected frames at steps 0, 1500, 3000"
python3 - "$tmp/run" <<'EOT' || fail "summary.json / probes.csv content"
import json, sys, csv
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
assert s["status"] == "finished" and s["particles"] == 18 and s["steps"] == 3000, s["status"]
assert s["steps_per_s"] > 0 and s["wall_s"] > 0 and s["mean_real_contacts"] > 0
assert s["settings"]["engine"]["damping"] == 0.5 and s["settings"]["engine"]["verlet_margin"] == 0.1  # defaults echoed
assert abs(s["energy_J"]["balance_residual_relative"]) < 1e-2, s["energy_J"]
assert s["energy_J"]["damping_dissipated"] > 0
rows = list(csv.DictReader(open(d + "/probes.csv")))
assert len(rows) == 13 and rows[-1]["step"] == "3000", len(rows)
# The rocks fall onto the floor: by the end the walls carry a downward force, at most the weight.
assert float(rows[-1]["walls_fz_N"]) < 0
EOT

# Restart: 1500 steps, then on from the checkpoint to 3000, equals the uninterrupted run bit for bit.
"$ballast" simulate "$tmp/box.toml" --out "$tmp/half" --steps 1500 >/dev/null
"$ballast" simulate "$tmp/box.toml" --out "$tmp/rest" --restart "$tmp/half/checkpoint.bin" >/dev/null
cmp -s "$tmp/run/checkpoint.bin" "$tmp/rest/checkpoint.bin" || fail "restart differs from the uninterrupted run"
# A restart into the folder it continues keeps the probe rows up to the checkpoint and writes the rest:
# probes.csv then equals the uninterrupted run's.
cp -r "$tmp/half" "$tmp/same"
"$ballast" simulate "$tmp/box.toml" --out "$tmp/same" --restart "$tmp/same/checkpoint.bin" >/dev/null
cmp -s "$tmp/run/probes.csv" "$tmp/same/probes.csv" || fail "probes.csv after a restart into the same folder differs from the uninterrupted run's"
# A damaged checkpoint (one flipped bit) and another scene's checkpoint are refused in one line.
python3 - "$tmp/half/checkpoint.bin" "$tmp/flipped.bin" <<'EOT'
import sys
b = bytearray(open(sys.argv[1], "rb").read()); b[len(b) // 2] ^= 0x10; open(sys.argv[2], "wb").write(b)
EOT
source "$(dirname "$0")/lib/expect_bad.sh"
expect_bad "checkpoint is damaged" simulate "$tmp/box.toml" --out "$tmp/r1" --restart "$tmp/flipped.bin"
write_scene "$tmp/other.toml" ""; sed -i 's/lattice_columns = \[3, 3\]/lattice_columns = [2, 2]/' "$tmp/other.toml"
sed -i 's/^kv = 2e9$/kv = 3e9/' "$tmp/other.toml"
expect_bad "belongs to another scene" simulate "$tmp/other.toml" --out "$tmp/r2" --restart "$tmp/half/checkpoint.bin"
# And the thread count changes nothing. 18 rocks are below every loop's parallel threshold: the
# summary says the run was serial whatever --threads asked for.
"$ballast" simulate "$tmp/box.toml" --out "$tmp/two" --threads 2 >/dev/null
cmp -s "$tmp/run/checkpoint.bin" "$tmp/two/checkpoint.bin" || fail "two threads differ from one"
python3 - "$tmp/two/summary.json" <<'EOT' || fail "threads in summary.json of a serial run"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["threads"] == 1 and s["threads_available"] == 2, (s["threads"], s["threads_available"])
loops = s["parallel_loops"]
assert loops["contact law"]["parallel_above"] == 256 and loops["integrate"]["parallel_above"] == 512, loops
assert all(loops[k]["threads"] == 1 for k in ("contact law", "sum forces", "integrate")), loops
assert loops["crushing"]["threads"] == 0, loops  # crushing is off: its loop never ran
EOT
# 530 rocks on a close lattice (neighbours' boxes overlap: thousands of candidate pairs), crushing
# on: every loop runs on two threads, and the state after 40 steps is the one-thread run's. The rocks
# start overlapping (their stored energy is not in the ledger), so the energy-balance stop is off.
"$ballast" generate --count 530 --grading 8/11 --seed 3 --out "$tmp/many" >/dev/null
cat > "$tmp/many.toml" <<EOT
[run]
steps = 40
max_initial_overlap = 0.2
[engine]
max_energy_residual = 0
[output]
vtk = false
[mechanisms]
crushing = true
[[material]]
name = "rock"
kv = 2e9
ks = 2e5
[[walls]]
type = "plane"
material = "rock"
size = 0.2
[[bodies]]
file = "$tmp/many/rocks.shapes.json"
material = "rock"
lattice_spacing = 0.012
lattice_origin = [-0.054, -0.054, 0.008]
lattice_columns = [10, 10]
EOT
for n in 1 2; do "$ballast" simulate "$tmp/many.toml" --out "$tmp/many$n" --threads $n >/dev/null; done
cmp -s "$tmp/many1/checkpoint.bin" "$tmp/many2/checkpoint.bin" || fail "530 rocks: two threads differ from one"
python3 - "$tmp/many1/summary.json" "$tmp/many2/summary.json" <<'EOT' || fail "threads in summary.json of a parallel run"
import json, sys
one, two = (json.load(open(f)) for f in sys.argv[1:])
assert one["particles"] == 530 and one["steps"] == 40
for s, n in ((one, 1), (two, 2)):
    assert s["threads"] == n, s["threads"]
    assert all(l["threads"] == n for l in s["parallel_loops"].values()), s["parallel_loops"]
EOT

# Bad scenes: one line naming the file, line and key; exit code 2; no output directory written.
expect_bad_scene() {  # $1 scene, $2 expected text
  expect_bad "$2" simulate "$1" --out "$tmp/bad"
  [ ! -e "$tmp/bad/summary.json" ] || fail "output written for a bad scene"
}
write_scene "$tmp/b1.toml" "dampingg = 0.3"
expect_bad_scene "$tmp/b1.toml" "b1.toml:4: engine.dampingg: unknown key"
write_scene "$tmp/b2.toml" ""; sed -i '0,/kv = 2e9/s//kv = -2e9/' "$tmp/b2.toml"
expect_bad_scene "$tmp/b2.toml" "kv: expected a positive normal volumetric stiffness"
write_scene "$tmp/b3.toml" ""; sed -i '0,/ks = 2e5/s//ks = 2e5\nfriction_deg = 95/' "$tmp/b3.toml"
expect_bad_scene "$tmp/b3.toml" "friction_deg: expected a friction angle from 0 to below 90"
write_scene "$tmp/b4.toml" "dt = 0.01"
expect_bad_scene "$tmp/b4.toml" "above the a-priori critical time step"
write_scene "$tmp/b8.toml" "dt_grow_margin = 0.5"
expect_bad_scene "$tmp/b8.toml" "b8.toml:4: engine.dt_grow_margin: expected a number in [1, 1000], got 0.5"
write_scene "$tmp/b9.toml" "dt = 0.0"
expect_bad_scene "$tmp/b9.toml" "b9.toml:4: engine.dt: expected a number > 0 s, got 0"
write_scene "$tmp/b5.toml" ""; sed -i 's/lattice_spacing = 0.016/lattice_spacing = 0.004/' "$tmp/b5.toml"
expect_bad_scene "$tmp/b5.toml" "overlap by more than 1 % of the smaller volume"
write_scene "$tmp/b6.toml" ""; sed -i 's|rocks/rocks.shapes.json|rocks/none.shapes.json|' "$tmp/b6.toml"
expect_bad_scene "$tmp/b6.toml" "none.shapes.json"
printf '[engine\ndamping = 0.3\n' > "$tmp/b7.toml"
expect_bad_scene "$tmp/b7.toml" "b7.toml:1:"
echo "simulate: all checks passed"
