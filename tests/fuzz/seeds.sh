#!/usr/bin/env bash
# Seed corpora for the fuzz targets, made in the build from small inputs of the kinds the tests use
# (nothing large is committed): `seeds.sh BALLAST DIR` fills DIR/<target>/ for every fuzz_<target>.
# A new target adds one `seed` line below naming the files it starts from (an empty seed folder is
# allowed: libFuzzer then starts from nothing).
set -euo pipefail
ballast=$1
out=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$out/.inputs
rm -rf "$out"
mkdir -p "$work"
cd "$work"

# Small inputs: a cube as OFF, the shapes the command line makes from it, tiny synthetic scans and a
# tiny generated set (so every reader starts from a valid file of its format).
printf 'OFF\n8 6 12\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n4 0 4 6 2\n4 1 3 7 5\n4 0 1 5 4\n4 2 6 7 3\n4 0 2 3 1\n4 4 5 7 6\n' > cube.off
printf 'COFF\n4 4 6\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n0 0 1 1 1 1 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n' > tetra.off
"$ballast" export cube.off cube.obj > /dev/null
"$ballast" export cube.off cube.stl > /dev/null
"$ballast" export cube.off cube.shapes.json > /dev/null
"$ballast" export cube.off cube_mm.shapes.json --units mm > /dev/null
printf 'solid t\n facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0 1 0\n   vertex 1 0 0\n  endloop\n endfacet\n facet normal 0 -1 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 0 1\n  endloop\n endfacet\n facet normal -1 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 0 0 1\n   vertex 0 1 0\n  endloop\n endfacet\n facet normal 1 1 1\n  outer loop\n   vertex 1 0 0\n   vertex 0 1 0\n   vertex 0 0 1\n  endloop\n endfacet\nendsolid t\n' > tetra_ascii.stl
"$ballast" make-scans --out scans --count 3 --seed 7 --triangles 120 --faces 6:8 --format mixed > /dev/null
"$ballast" generate --count 2 --seed 3 --out gen > /dev/null
"$ballast" export gen/rocks.shapes.json pack.txt > /dev/null
printf 'ply\nformat ascii 1.0\ncomment a cube\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n4 0 4 6 2\n4 1 3 7 5\n4 0 1 5 4\n4 2 6 7 3\n4 0 2 3 1\n4 4 5 7 6\n' > cube_ascii.ply
printf 'ply\r\nformat ascii 1.0\r\nelement vertex 4\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\nproperty uchar red\r\nend_header\r\n0 0 0 1\r\n1 0 0 2\r\n0 1 0 3\r\n0 0 1 4\r\n' > cloud_crlf.ply
printf 'x y z\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0.5,0.5,0.5,0,0,1\n# a comment\n1;1;1\n' > cloud.xyz
printf '# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 5\nDATA ascii\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nnan nan nan\n' > cloud_ascii.pcd
{
  printf 'VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 2\nPOINTS 4\nDATA binary\n'
  python3 -c 'import struct,sys; sys.stdout.buffer.write(b"".join(struct.pack("<fffI", *p) for p in [(0,0,0,1),(1,0,0,2),(0,1,0,3),(0,0,1,4)]))'
} > cloud_binary.pcd
{
  # binary_compressed: LZF of 48 bytes as literal runs (control byte n-1, then n bytes), fields transposed.
  printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA binary_compressed\n'
  python3 -c '
import struct, sys
xs, ys, zs = (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)
raw = b"".join(struct.pack("<4f", *c) for c in (xs, ys, zs))
packed = bytes([31]) + raw[:32] + bytes([15]) + raw[32:]
sys.stdout.buffer.write(struct.pack("<II", len(packed), len(raw)) + packed)'
} > cloud_compressed.pcd

# The simulator's readers. A scene whose body is the cube the scene target leaves beside it; its
# checkpoint without the trailing checksum (fuzz_checkpoint appends it); configs and recordings with
# the leading byte that picks the reader (0: Hummel config / recording, 1: crush-test config / PSD).
source "$root/tests/cli/lib/floor_scene.sh"
floor_scene scene.toml cube.off 'gravity = [0.0, 0.0, -9.81]' 'velocity = [0.0, 0.0, -0.1]'
sed -i 's/^steps = 2000/steps = 20/' scene.toml
floor_scene scene_gen.toml gen/rocks.shapes.json "" ""
sed -i -e 's/^steps = 2000/steps = 20/' -e 's/^lattice_spacing = .*/lattice_spacing = 0.06/' -e 's/^lattice_origin = .*/lattice_origin = [0.0, 0.0, 0.04]/' scene_gen.toml
"$ballast" simulate scene_gen.toml --out run --quiet > /dev/null
head -c -8 run/checkpoint.bin > checkpoint.cut
{ printf '\0'; cat "$root/sim/scenes/yade-peer-hummel.toml"; } > hummel.cfg
{ printf '\0'; printf '[hummel]\npeak_forces_N = [30e3, 60e3]\nseed = 4\nhold_s = 0.01\n'; } > hummel_small.cfg
{ printf '\1'; printf '[crush_test]\n'; } > crush.cfg
{ printf '\0'; printf '# press export\ntime [s];Displacement (mm);Force kN\n0;0,0;0,0\n1;1,5;2,5\n2;3,0;9,0\n3;4,0;20,0\n4;3,5;8,0\n5;3,0;0,5\n'; } > rec_semicolon.csv
{ printf '\0'; printf 'time_s,displacement_mm,force_N,phase\n0,0,0,load\n1,1,100,load\n2,2,400,load\n3,2.5,900,load\n4,2.2,300,unload\n5,2.0,10,unload\n'; } > rec_phase.csv
{ printf '\1'; printf 'sieve_mm,passing_before_percent,passing_after_percent\n63,100,100\n50,80,85\n40,30,40\n31.5,5,12\n22.4,0,3\n'; } > psd.csv

seed() {  # seed TARGET FILE...
  local target=$1; shift
  mkdir -p "$out/$target"
  for f in "$@"; do cp "$f" "$out/$target/"; done
}
seed stl cube.stl tetra_ascii.stl scans/*.stl
seed obj cube.obj scans/*.obj
seed off cube.off tetra.off
seed ply cube_ascii.ply cloud_crlf.ply scans/*.ply
seed pcd cloud_ascii.pcd cloud_binary.pcd cloud_compressed.pcd
seed xyz cloud.xyz
seed shape_set cube.shapes.json cube_mm.shapes.json gen/rocks.shapes.json
seed yade_text pack.txt
seed scene scene.toml scene_gen.toml
seed checkpoint checkpoint.cut
seed hummel_config hummel.cfg hummel_small.cfg crush.cfg
seed recording rec_semicolon.csv rec_phase.csv psd.csv
rm -rf "$work"
