// The Hummel device's geometry, shared by the filling and the loading (hummel.h).
#pragma once
#include <cmath>

#include "ballast/sim/scenarios/hummel.h"

namespace ballast::sim::hummel_detail {

struct Device {
  int rock = 0, steel = 0;  // material indices
};

inline double inner_radius(const HummelSettings& s) { return s.tube_corner_radius_m * std::cos(M_PI / s.tube_segments); }

// Adds the materials (rock, steel and the explicit rock–steel pair law if set) and the tube with its
// base as steel facets.
Device add_device(World& w, const HummelSettings& s);
// The decagonal plate, its bottom at z_bottom.
ConvexPolyhedron plate_polyhedron(const HummelSettings& s, double z_bottom);

}  // namespace ballast::sim::hummel_detail
