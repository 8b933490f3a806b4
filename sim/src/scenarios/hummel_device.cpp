#include "hummel_device.h"

#include "ballast/sim/scene.h"

namespace ballast::sim::hummel_detail {

Device add_device(World& w, const HummelSettings& s) {
  Device d;
  d.rock = w.materials.add(s.rock, "rock");
  d.steel = w.materials.add(s.steel, "steel");
  auto facets = prism_tube_facets(s.tube_corner_radius_m, s.tube_height_m, s.tube_segments, 0.0);
  const auto cap = prism_cap_facets(s.tube_corner_radius_m, s.tube_segments, 0.0, true);
  facets.insert(facets.end(), cap.begin(), cap.end());
  add_wall_facets(w, facets, d.steel, 0.05);
  return d;
}

ConvexPolyhedron plate_polyhedron(const HummelSettings& s, double z_bottom) {
  const double r_corner = (inner_radius(s) - s.plate_clearance_m) / std::cos(M_PI / s.tube_segments);
  std::vector<Vec3> pts;
  for (int k = 0; k < s.tube_segments; ++k) {
    const double t = 2.0 * M_PI * k / s.tube_segments;
    for (double z : {z_bottom, z_bottom + s.plate_thickness_m}) pts.emplace_back(r_corner * std::cos(t), r_corner * std::sin(t), z);
  }
  return ConvexPolyhedron::from_points(pts);
}

}  // namespace ballast::sim::hummel_detail
