// Synthetic scans with ground truth: a random convex polyhedron (random_tangent_polyhedron, so the face
// count is exact), triangulated densely as a scanner would (a geodesic sphere of the wanted triangle
// count projected radially onto the surface, so triangles straddle the edges and cut them slightly,
// like a real scan), with Gaussian surface noise and optional holes. Used to build scans/, by
// `ballast make-scans`, by the tests and by the benchmarks (which make their 1M-triangle scans at run
// time). Only uniform01/standard_normal draws: a seed gives the same scan everywhere.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/random_shapes.h"
#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

enum class ScanForm { Equant, Flat, Elongated };
const char* to_string(ScanForm form);

// Each hole removes about 0.5 % of the surface: 20 remove at most a tenth, so the scan stays a scan.
inline constexpr int kMaxSyntheticHoles = 20;
// Random tangent polyhedra with 8 or more faces rarely turn by more than this at every edge.
inline constexpr double kMaxSyntheticCreaseDeg = 45.0;

struct SyntheticScanSpec {
  int faces = 12;                 // face count of the true polyhedron, >= 4
  ScanForm form = ScanForm::Equant;
  double r_eq_m = 0.025;          // equivalent-sphere radius of the true polyhedron
  int triangles = 20000;          // approximate triangle count of the scan (>= 80)
  double noise_rel = 0.005;       // standard deviation of the surface noise, relative to r_eq
  int holes = 0;                  // small holes cut into the mesh (each about 0.5 % of the surface), <= 20
  // Every edge of the truth turns the surface by at least this angle (between the two face normals):
  // a crease of a few degrees under 1 % noise is not a face anyone could see, so such draws are redrawn.
  double min_crease_deg = 10;
};

struct SyntheticScan {
  ConvexPolyhedron truth;  // metres, already rotated and placed
  TriangleMesh mesh;       // metres
  SyntheticScanSpec spec;
  double min_face_fraction = 0;  // smallest true face area over the true surface
};

// Draws a polyhedron and its scan. Semi-axes: equant 1:1:1 up to +-15 %, flat 1:1:0.45, elongated
// 2.2:1:1 (before scaling to r_eq), then a uniform random rotation and an offset of a few r_eq.
SyntheticScan make_synthetic_scan(Rng& rng, const SyntheticScanSpec& spec);

// The same scan of a rock made elsewhere (e.g. by the Voronoi generator), at its own size: the rock in
// its principal frame (the mesh's directions stretched by its extents), then a uniform random rotation,
// an offset, the mesh, snapping, holes and noise as above. spec.faces and spec.r_eq_m are the rock's;
// spec.form and spec.min_crease_deg are only recorded.
SyntheticScan make_synthetic_scan_of(Rng& rng, const ConvexPolyhedron& rock, const SyntheticScanSpec& spec);

// The smallest angle, in degrees, between the normals of two adjacent faces: the faintest crease.
double smallest_crease_deg(const ConvexPolyhedron& p);

// The ground truth as JSON: units, planes (outward unit normal n and offset d with n.x <= d, in the
// stated unit), faces, vertices, volume_m3, r_eq_m, surface_m2, face area fractions, the spec.
nlohmann::json truth_json(const SyntheticScan& scan, const std::string& units, double seed_note = -1);

// A point cloud as a scanner without a mesher gives it: `points` points drawn area-uniformly on the
// mesh's triangles, each moved by Gaussian noise of standard deviation noise_abs (file units). Same
// seed, same cloud.
TriangleMesh sample_point_cloud(const TriangleMesh& mesh, int points, Rng& rng, double noise_abs = 0);

// Scan writers (atomic). `scale` multiplies coordinates (1000 writes millimetres).
void write_xyz(const TriangleMesh& cloud, const std::string& path, double scale = 1.0);  // "x y z" lines
void write_binary_stl(const TriangleMesh& mesh, const std::string& path, double scale = 1.0);
void write_binary_ply(const TriangleMesh& mesh, const std::string& path, double scale = 1.0);
void write_ascii_obj(const TriangleMesh& mesh, const std::string& path, double scale = 1.0);

}  // namespace ballast::scan
