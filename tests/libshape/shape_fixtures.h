// Shapes with known answers, and families of random shapes, for the kernel's property tests.
#pragma once
#include <cmath>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/random_shapes.h"

namespace ballast::test {

inline ConvexPolyhedron box(double a, double b, double c, const Vec3& origin = Vec3::Zero()) {
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) v.push_back(origin + Vec3(i & 1 ? a : 0, i & 2 ? b : 0, i & 4 ? c : 0));
  return ConvexPolyhedron::from_mesh(v, {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}});
}
inline ConvexPolyhedron cube(double a, const Vec3& origin = Vec3::Zero()) { return box(a, a, a, origin); }

// Regular tetrahedron with edge a (vertices of alternate cube corners).
inline ConvexPolyhedron tetrahedron(double a) {
  const double s = a / std::sqrt(8.0);
  std::vector<Vec3> v{{s, s, s}, {s, -s, -s}, {-s, s, -s}, {-s, -s, s}};
  return ConvexPolyhedron::from_points(v);
}

// Regular octahedron with edge a.
inline ConvexPolyhedron octahedron(double a) {
  const double r = a / std::sqrt(2.0);
  std::vector<Vec3> v{{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  return ConvexPolyhedron::from_points(v);
}

// Random shapes of 4 to 60 faces, including thin slabs and needles, placed and turned at random.
inline std::vector<ConvexPolyhedron> random_family(Rng& rng, int count) {
  std::vector<ConvexPolyhedron> out;
  for (int i = 0; i < count; ++i) {
    const int faces = 4 + static_cast<int>(uniform01(rng) * 57);
    Vec3 axes(1, 1, 1);
    switch (i % 4) {
      case 1: axes = Vec3(1, 1, 0.02); break;   // thin slab
      case 2: axes = Vec3(0.03, 0.03, 1); break;  // needle
      case 3: axes = Vec3(1, 0.6, 0.3); break;
      default: break;
    }
    const double size = 0.01 + 0.03 * uniform01(rng);  // 10..40 mm, like ballast
    ConvexPolyhedron p = random_tangent_polyhedron(rng, faces, axes * size);
    const Vec3 at = uniform01_vec3(rng) - Vec3(0.5, 0.5, 0.0);
    out.push_back(p.transformed(random_rotation(rng).toRotationMatrix(), at));
  }
  return out;
}

inline double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(a), std::abs(b)); }

}  // namespace ballast::test
