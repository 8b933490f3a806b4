// Per-rock shape descriptors and their pooling over a set: what `ballast stats` writes and
// `ballast compare` compares. Every definition is in docs/stats.md; in short:
//   counts        faces, vertices, edges as built, and again after the small-face / short-edge
//                 filter (SmallFaceFilter), so that scan-derived and generated rocks compare alike;
//   sizes         volume, surface area, r_eq = (3V/4pi)^(1/3);
//   dimensions    L >= I >= S as the extents along the principal axes of inertia (the method of
//                 principal_extents, as `ballast info` prints), and the minimal-width box of
//                 sieve_size.h, whose intermediate extent is the sieve size;
//   form          elongation I/L, flatness S/I (Zingg), L/S, Wadell sphericity pi^(1/3)(6V)^(2/3)/A;
//   orientation   the surface-orientation tensor F = (1/A) sum_f A_f n_f n_f^T (Bagi & Orosz), trace 1,
//                 its eigenvalues F1 >= F2 >= F3 and the indices F3/F2 and F2/F1, which equal I/L and
//                 S/I for a box;
//   per face      area (m^2) and area as a fraction of the surface; per face corner the interior angle
//                 of the face polygon; per edge the interior dihedral angle pi - angle(n1, n2).
// SI units; angles in radians in memory (the writers say degrees where they convert).
// Cost: O(faces * vertices) per rock (the minimal-width box dominates), no allocation per call
// beyond the output vectors.
#pragma once
#include <span>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast {

// Faces smaller than min_face_area_fraction of the rock's surface are removed: their planes are
// dropped and the remaining half-spaces intersected again, so the neighbours grow over the gap (a
// truncated corner becomes a corner again: a triangle's 3 vertices become 1). Then edges shorter than
// min_edge_length_ratio * r_eq are contracted (their two vertices count as one). Scan-derived
// polyhedra carry tiny faces and edges that a generated cell of the same look does not (Neper calls
// the cure regularisation); counts compare only after the same filter on both sides.
struct SmallFaceFilter {
  double min_face_area_fraction = 0.01;
  double min_edge_length_ratio = 0.05;
  std::string text() const;  // one line for reports: "faces < 1 % of the surface, edges < 0.05 r_eq"
};

struct RockDescriptors {
  int faces = 0, vertices = 0, edges = 0;
  // After the filter, of the polyhedron without the small faces: vertices = classes of vertices
  // joined by short edges; faces = faces with at least 3 distinct classes; edges = V + F - 2 (Euler).
  // (Should the polyhedron be unbounded without the small faces, the small faces' vertices are
  // joined into one class each instead.)
  int faces_filtered = 0, vertices_filtered = 0, edges_filtered = 0;
  double volume_m3 = 0.0, surface_area_m2 = 0.0, r_eq_m = 0.0;
  double L_m = 0.0, I_m = 0.0, S_m = 0.0;  // extents along the principal axes of inertia
  double elongation = 0.0, flatness = 0.0, L_over_S = 0.0;
  double sphericity = 0.0;                             // Wadell
  double sot_F1 = 0.0, sot_F2 = 0.0, sot_F3 = 0.0;     // eigenvalues, descending, sum 1
  double sot_elongation = 0.0, sot_flatness = 0.0;     // F3/F2, F2/F1
  double box_L_m = 0.0, box_I_m = 0.0, box_S_m = 0.0;  // minimal-width box
  double sieve_size_m = 0.0;                           // = box_I_m
  double mean_face_area_m2 = 0.0;                      // surface / faces (unfiltered)
};

// The multi-valued quantities, one entry per face, face corner or edge, appended rock after rock.
// The `_filtered` ones are those of the regularised rock (below): what `generate --match` compares, so
// that `compare` tests the very statistics the match targets.
struct PooledValues {
  std::vector<double> face_area_m2, face_area_fraction;
  std::vector<double> face_angle_rad;      // per face corner
  std::vector<double> dihedral_angle_rad;  // per edge
  std::vector<double> face_area_fraction_filtered, face_angle_filtered_rad, dihedral_angle_filtered_rad;
  void clear();
};

// The rock without its faces below the filter's area fraction (their planes dropped, the rest
// intersected again; short edges are not contracted); the rock itself when none is that small or the
// rest would be unbounded.
ConvexPolyhedron regularised(const ConvexPolyhedron& rock, const SmallFaceFilter& filter);

// Descriptors of one rock; when `pooled` is given, its per-face values are appended to it.
RockDescriptors describe_rock(const ConvexPolyhedron& rock, const SmallFaceFilter& filter = {},
                              PooledValues* pooled = nullptr);

// One named statistic of a set: its values (one per rock, or pooled), SI unit, and for reports a
// display unit with the factor from SI.
struct Statistic {
  std::string name;     // e.g. "flatness", "face_angle_deg"
  std::string unit;     // "1" for dimensionless, "m", "m^2", "deg", ...
  std::string label;    // plain words for tables: "flatness S/I"
  bool pooled = false;  // true: one value per face / corner / edge
  std::string display_unit;
  double display_factor = 1.0;  // display value = value * factor
  std::vector<double> values;
};

struct SetDescriptors {
  SmallFaceFilter filter;
  std::vector<RockDescriptors> rocks;
  PooledValues pooled;
  // Every statistic, per-rock ones first, in a fixed order (docs/stats.md lists them); angles in degrees.
  std::vector<Statistic> statistics() const;
};

SetDescriptors describe_set(std::span<const ConvexPolyhedron> rocks, const SmallFaceFilter& filter = {});

// The columns of shapes.csv for one rock (after `name`), and their header names with units.
std::vector<std::string> rock_csv_header();
std::vector<double> rock_csv_values(const RockDescriptors& d);

}  // namespace ballast
