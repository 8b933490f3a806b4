# Shared by tests/cli/robustness_dem.sh and tests/fuzz/seeds.sh (sourced): `floor_scene FILE ROCKS
# ENGINE BODIES` writes a small scene: rocks from the shape file ROCKS on a lattice of 2 x 2 columns
# above a steel floor, 2000 steps; ENGINE is extra text for [engine], BODIES for the [[bodies]] entry.
floor_scene() {
  cat > "$1" <<EOT
[engine]
damping = 0.3
threads = 1
$3
[run]
steps = 2000
[output]
probe_every = 250
vtk_every = 0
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
size = 0.2
[[bodies]]
file = "$2"
material = "rock"
lattice_spacing = 0.016
lattice_origin = [-0.016, -0.016, 0.012]
lattice_columns = [2, 2]
$4
EOT
}
