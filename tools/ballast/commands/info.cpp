// `ballast info SET...`: reads shapes in any supported format and prints their geometry, one row per
// rock and a summary per file. Exact mass properties from the kernel; dimensions L >= I >= S are the
// extents along the principal axes of inertia.
#include <cstdio>
#include <iostream>

#include "../commands.h"
#include "ballast/shape/io/shape_set.h"

namespace ballast::cli {
namespace {

Vec3 principal_extents(const ConvexPolyhedron& p) {
  const ConvexPolyhedron q = p.in_principal_frame();
  Vec3 e = q.bounds().size();
  std::sort(e.data(), e.data() + 3, std::greater<double>());
  return e;
}

int run(Args& args) {
  const bool json = args.flag("json");
  args.finish();
  if (args.positionals().empty()) throw CliError("expected one or more shape files (see --help)");
  nlohmann::json all = nlohmann::json::array();
  for (const std::string& path : args.positionals()) {
    const io::ShapeSet set = io::read_shapes_any(path);
    if (set.shapes.empty()) throw CliError(path + ": the set holds no shapes");
    double faces = 0, vertices = 0, volume = 0, r_eq = 0;
    if (!json) {
      std::printf("%s: %zu shape%s (lengths in mm, volume in cm^3, L >= I >= S along the principal axes)\n",
                  path.c_str(), set.shapes.size(), set.shapes.size() == 1 ? "" : "s");
      std::printf("  %-24s %5s %5s %5s %10s %8s %7s %7s %7s %7s\n", "name", "faces", "verts", "edges", "volume",
                  "r_eq", "L", "I", "S", "sphere");
    }
    for (const auto& e : set.shapes) {
      const ConvexPolyhedron& p = e.shape;
      const Vec3 d = principal_extents(p);
      const double sphericity = std::cbrt(M_PI) * std::pow(6.0 * p.volume(), 2.0 / 3.0) / p.surface_area();
      faces += p.num_faces();
      vertices += p.num_vertices();
      volume += p.volume();
      r_eq += p.r_eq();
      if (json) {
        all.push_back({{"file", path},        {"name", e.name},           {"faces", p.num_faces()},
                       {"vertices", p.num_vertices()}, {"edges", p.num_edges()}, {"volume_m3", p.volume()},
                       {"surface_m2", p.surface_area()}, {"r_eq_m", p.r_eq()},
                       {"centroid_m", {p.centroid().x(), p.centroid().y(), p.centroid().z()}},
                       {"principal_moments_m5", {p.mass().principal_moments(0), p.mass().principal_moments(1),
                                                 p.mass().principal_moments(2)}},
                       {"L_m", d(0)},         {"I_m", d(1)},              {"S_m", d(2)},
                       {"wadell_sphericity", sphericity}});
      } else {
        std::printf("  %-24.24s %5d %5d %5d %10.4f %8.2f %7.2f %7.2f %7.2f %7.3f\n", e.name.c_str(), p.num_faces(),
                    p.num_vertices(), p.num_edges(), p.volume() * 1e6, p.r_eq() * 1e3, d(0) * 1e3, d(1) * 1e3,
                    d(2) * 1e3, sphericity);
      }
    }
    if (!json) {
      const double n = static_cast<double>(set.shapes.size());
      std::printf("  mean: %.2f faces, %.2f vertices, volume %.4f cm^3, r_eq %.2f mm; total volume %.4f cm^3\n",
                  faces / n, vertices / n, volume / n * 1e6, r_eq / n * 1e3, volume * 1e6);
    }
  }
  if (json) std::cout << all.dump(2) << "\n";
  return 0;
}

}  // namespace

const Command kInfo{"info", "print the geometry of shapes (any supported format)",
                    "usage: ballast info FILE... [--json]\n\n"
                    "Reads each FILE (.shapes.json, .off, .obj, .stl, Yade .txt), validates every polyhedron and\n"
                    "prints per rock: faces, vertices, edges, volume, r_eq (radius of the sphere of equal volume),\n"
                    "dimensions L >= I >= S (extents along the principal axes of inertia) and Wadell sphericity,\n"
                    "then the means. --json prints the same in SI units (m, m^2, m^3; moments per unit density, m^5).\n",
                    run,
                    {"json"}};

}  // namespace ballast::cli
