#include "ballast/shape/random_shapes.h"

#include <cmath>

namespace ballast {

double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double standard_normal(Rng& rng) {
  // Box-Muller; 1 - u keeps the logarithm finite.
  const double u = 1.0 - uniform01(rng), v = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
}

Vec3 uniform01_vec3(Rng& rng) {
  const double z = uniform01(rng), y = uniform01(rng), x = uniform01(rng);
  return Vec3(x, y, z);
}

Vec3 standard_normal_vec3(Rng& rng) {
  const double z = standard_normal(rng), y = standard_normal(rng), x = standard_normal(rng);
  return Vec3(x, y, z);
}

Vec3 random_unit_vector(Rng& rng) {
  while (true) {
    const Vec3 g = standard_normal_vec3(rng);
    const double n = g.norm();
    if (n > 1e-12) return g / n;
  }
}

Quat random_rotation(Rng& rng) {
  while (true) {
    // Drawn z, y, x, then w (Eigen's constructor takes w, x, y, z).
    const Vec3 v = standard_normal_vec3(rng);
    const double w = standard_normal(rng);
    Quat q(w, v.x(), v.y(), v.z());
    const double n = q.norm();
    if (n > 1e-12) {
      q.coeffs() /= n;
      return q;
    }
  }
}

ConvexPolyhedron random_tangent_polyhedron(Rng& rng, int faces, const Vec3& semi_axes) {
  if (faces < 4) throw GeometryError("a polyhedron needs at least 4 faces, asked for " + std::to_string(faces));
  for (int attempt = 0; attempt < 10000; ++attempt) {
    std::vector<Plane> planes;
    for (int i = 0; i < faces; ++i) planes.push_back({random_unit_vector(rng), 1.0});
    try {
      ConvexPolyhedron p = ConvexPolyhedron::from_halfspaces(planes);
      double far = 0.0;
      for (const Vec3& v : p.vertices()) far = std::max(far, v.norm());
      if (far > (faces < 8 ? 8.0 : 3.0) || p.num_faces() != faces) continue;
      return p.scaled(semi_axes);
    } catch (const GeometryError&) {
      // unbounded draw (all normals in one half-space): draw again
    }
  }
  throw GeometryError("could not draw a bounded polyhedron with " + std::to_string(faces) + " faces");
}

}  // namespace ballast
