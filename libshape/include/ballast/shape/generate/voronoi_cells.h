// Stage 2 of the Voronoi generator: the cells of a periodic Voronoi tessellation, by voro++.
//
// One voro++ container computes every cell of a batch (far faster than cutting cells one by one).
// The cube is periodic in x, y and z, so every cell is complete (no wall faces, no boundary bias)
// and the set of cells is an unbiased sample of the tessellation.
#pragma once
#include <functional>
#include <span>
#include <vector>

#include "ballast/shape/types.h"

namespace ballast::generate {

struct VoronoiCell {
  int nucleus_id = -1;                  // index into the nuclei given
  Vec3 nucleus = Vec3::Zero();          // its position in the cube
  std::vector<Vec3> vertices;           // relative to the nucleus (cells may cross the periodic faces)
  std::vector<std::vector<int>> faces;  // counter-clockwise seen from outside (the kernel's convention)
  double volume = 0.0;                  // from voro++
  Vec3 centroid = Vec3::Zero();         // relative to the nucleus, from voro++
};

// Calls `visit` once per nucleus whose cell voro++ computes, in voro++'s block order (deterministic
// for given nuclei), until it returns false. Cells are computed lazily, so stopping early saves the
// rest. The VoronoiCell passed is reused between calls: copy what you keep.
// Errors (GeometryError): side <= 0, a nucleus outside [0, side)^3.
void for_each_periodic_voronoi_cell(std::span<const Vec3> nuclei, double side,
                                    const std::function<bool(const VoronoiCell&)>& visit);

}  // namespace ballast::generate
