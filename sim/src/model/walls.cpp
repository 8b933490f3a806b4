#include "ballast/sim/walls.h"

#include <cmath>

#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

Facet facing(Facet f, const Vec3& normal) {
  if (f.normal().dot(normal) < 0.0) std::swap(f.v[1], f.v[2]);
  return f;
}

}  // namespace

std::vector<ConvexPolyhedron> facet_solids(const std::vector<Facet>& facets, double thickness_m) {
  if (!(thickness_m > 0.0)) throw InputError("wall thickness: expected a positive length in m");
  double scale = 0.0;
  for (const auto& f : facets) {
    const double a = 0.5 * (f.v[1] - f.v[0]).cross(f.v[2] - f.v[0]).norm();
    const double l = std::max({(f.v[1] - f.v[0]).norm(), (f.v[2] - f.v[1]).norm(), (f.v[0] - f.v[2]).norm()});
    if (!(a > 1e-9 * l * l)) throw InputError("wall facet with no area (collinear or repeated vertices)");
    scale = std::max(scale, l);
  }
  const double tol = 1e-9 * scale;
  auto same = [&](const Vec3& p, const Vec3& q) { return (p - q).norm() <= tol; };

  std::vector<ConvexPolyhedron> solids;
  solids.reserve(facets.size());
  for (size_t i = 0; i < facets.size(); ++i) {
    const Facet& f = facets[i];
    const Vec3 n = f.normal();
    std::vector<Plane> planes;
    planes.push_back({n, n.dot(f.v[0])});
    planes.push_back({-n, -(n.dot(f.v[0]) - thickness_m)});
    for (int e = 0; e < 3; ++e) {
      const Vec3 &p = f.v[e], &q = f.v[(e + 1) % 3];
      Vec3 side = (q - p).cross(n).normalized();
      // An edge shared with another facet (traversed the other way there) is bisected.
      for (size_t j = 0; j < facets.size(); ++j) {
        if (j == i) continue;
        const Facet& g = facets[j];
        for (int k = 0; k < 3; ++k)
          if (same(g.v[k], q) && same(g.v[(k + 1) % 3], p)) {
            const Vec3 other = (p - q).cross(g.normal()).normalized();
            const Vec3 bis = side - other;
            if (bis.norm() > 1e-6) side = bis.normalized();
          }
      }
      planes.push_back({side, side.dot(p)});
    }
    solids.push_back(ConvexPolyhedron::from_halfspaces(planes));
  }
  return solids;
}

std::vector<Facet> prism_tube_facets(double corner_radius_m, double height_m, int segments, double z0_m) {
  if (!(corner_radius_m > 0.0)) throw InputError("tube radius: expected a positive length in m");
  if (!(height_m > 0.0)) throw InputError("tube height: expected a positive length in m");
  if (segments < 3) throw InputError("tube segments: expected at least 3 sides");
  std::vector<Facet> out;
  const double z1 = z0_m + height_m;
  for (int k = 0; k < segments; ++k) {
    const double t0 = 2.0 * M_PI * k / segments, t1 = 2.0 * M_PI * (k + 1) / segments;
    const Vec3 a(corner_radius_m * std::cos(t0), corner_radius_m * std::sin(t0), z0_m);
    const Vec3 b(corner_radius_m * std::cos(t1), corner_radius_m * std::sin(t1), z0_m);
    const Vec3 c(b.x(), b.y(), z1), d(a.x(), a.y(), z1);
    const Vec3 inward = -Vec3(std::cos(0.5 * (t0 + t1)), std::sin(0.5 * (t0 + t1)), 0.0);
    out.push_back(facing({{a, b, c}}, inward));
    out.push_back(facing({{a, c, d}}, inward));
  }
  return out;
}

std::vector<Facet> prism_cap_facets(double corner_radius_m, int segments, double z_m, bool facing_up) {
  if (!(corner_radius_m > 0.0)) throw InputError("cap radius: expected a positive length in m");
  if (segments < 3) throw InputError("cap segments: expected at least 3 sides");
  std::vector<Facet> out;
  const Vec3 centre(0.0, 0.0, z_m);
  for (int k = 0; k < segments; ++k) {
    const double t0 = 2.0 * M_PI * k / segments, t1 = 2.0 * M_PI * (k + 1) / segments;
    const Vec3 a(corner_radius_m * std::cos(t0), corner_radius_m * std::sin(t0), z_m);
    const Vec3 b(corner_radius_m * std::cos(t1), corner_radius_m * std::sin(t1), z_m);
    out.push_back(facing({{centre, a, b}}, facing_up ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ())));
  }
  return out;
}

std::vector<Facet> square_facets(const Vec3& centre, const Vec3& normal, double size_m) {
  if (!(size_m > 0.0)) throw InputError("wall size: expected a positive length in m");
  const Vec3 n = normal.normalized();
  const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  const double h = 0.5 * size_m;
  const Vec3 a = centre - h * t1 - h * t2, b = centre + h * t1 - h * t2, c = centre + h * t1 + h * t2,
             d = centre - h * t1 + h * t2;
  return {facing({{a, b, c}}, n), facing({{a, c, d}}, n)};
}

}  // namespace ballast::sim
