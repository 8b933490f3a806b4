// Shape statistics of a set of rocks, pooled per quantity, and their distances between two sets.
//
// Per rock: face count, vertex count, elongation I/L and flatness S/I (Zingg) with L >= I >= S the
// extents along the principal axes of inertia (the same dimensions `ballast info` prints). Per face:
// its area as a fraction of the rock's surface. Per face corner: the interior angle of the face
// polygon. Per edge: the interior dihedral angle, pi - angle between the two outward normals.
// All are scale-invariant, so sets of different sizes compare by form alone. No small-face filter is
// applied: compare scan-derived and generated sets only after the same filter (docs/shapes.md).
#pragma once
#include <span>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast {

struct ShapeStatistics {
  std::vector<double> faces, vertices;       // per rock
  std::vector<double> face_area_fractions;   // per face
  std::vector<double> face_angles_rad;       // per face corner
  std::vector<double> dihedral_angles_rad;   // per edge
  std::vector<double> elongation, flatness;  // per rock: I/L, S/I

  void add(const ConvexPolyhedron& rock);
  size_t rocks() const { return faces.size(); }
};

ShapeStatistics shape_statistics(std::span<const ConvexPolyhedron> rocks);

// Extents along the principal axes of inertia, sorted: (L, I, S).
Vec3 principal_extents(const ConvexPolyhedron& rock);

// Two-sample Kolmogorov–Smirnov distance sup_x |F_a(x) - F_b(x)|, in [0, 1]; 1 if a sample is empty.
double ks_distance(std::vector<double> a, std::vector<double> b);

struct StatisticDistance {
  std::string name;  // faces, vertices, face_area_fraction, face_angle, dihedral_angle, elongation, flatness
  double ks = 0.0;
};
// The seven distances, in the order above.
std::vector<StatisticDistance> statistic_distances(const ShapeStatistics& a, const ShapeStatistics& b);

}  // namespace ballast
