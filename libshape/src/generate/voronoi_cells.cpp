#include "ballast/shape/generate/voronoi_cells.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "ballast/shape/io/number_text.h"
#include "voro++.hh"

namespace ballast::generate {

void for_each_periodic_voronoi_cell(std::span<const Vec3> nuclei, double side,
                                    const std::function<bool(const VoronoiCell&)>& visit) {
  if (!(side > 0.0) || !std::isfinite(side))
    throw GeometryError("voronoi cells: box side must be positive, got " + io::exact_decimal(side));
  // voro++ is fastest with about five particles per block.
  const int blocks = std::max(1, static_cast<int>(std::lround(std::cbrt(nuclei.size() / 5.0))));
  voro::container box(0.0, side, 0.0, side, 0.0, side, blocks, blocks, blocks, true, true, true, 8);
  for (size_t i = 0; i < nuclei.size(); ++i) {
    const Vec3& p = nuclei[i];
    if (!((p.array() >= 0.0).all() && (p.array() < side).all()))
      throw GeometryError("voronoi cells: nucleus " + std::to_string(i) + " lies outside the periodic cube");
    box.put(static_cast<int>(i), p.x(), p.y(), p.z());
  }
  // The plain voronoicell suffices: a fully periodic container has no walls, so neighbour ids
  // (voronoicell_neighbor) are not needed to detect boundary cells, and tracking them costs time.
  voro::voronoicell cell;
  voro::c_loop_all loop(box);
  VoronoiCell out;
  std::vector<double> xyz;
  std::vector<int> face_list;
  if (!loop.start()) return;
  do {
    if (!box.compute_cell(cell, loop)) continue;  // cannot happen without walls; skip defensively
    out.nucleus_id = loop.pid();
    double x, y, z;
    loop.pos(x, y, z);
    out.nucleus = Vec3(x, y, z);
    cell.vertices(xyz);  // relative to the nucleus
    out.vertices.resize(xyz.size() / 3);
    for (size_t v = 0; v < out.vertices.size(); ++v) out.vertices[v] = Vec3(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]);
    // face_vertices: for each face its vertex count, then the indices. voro++ 0.4.6 orders them
    // clockwise seen from outside (from_mesh reports "wound clockwise" on them as they come), so
    // each loop is reversed into the kernel's counter-clockwise order. The tests pin this.
    cell.face_vertices(face_list);
    size_t nf = 0;
    for (size_t k = 0; k < face_list.size(); k += face_list[k] + 1) ++nf;
    out.faces.resize(nf);
    size_t f = 0;
    for (size_t k = 0; k < face_list.size(); k += face_list[k] + 1, ++f) {
      out.faces[f].assign(face_list.begin() + k + 1, face_list.begin() + k + 1 + face_list[k]);
      std::reverse(out.faces[f].begin(), out.faces[f].end());
    }
    out.volume = cell.volume();
    cell.centroid(x, y, z);
    out.centroid = Vec3(x, y, z);
    if (!visit(out)) return;
  } while (loop.inc());
}

}  // namespace ballast::generate
