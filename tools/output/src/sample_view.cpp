#include "ballast/output/sample_view.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ballast/shape/report/html.h"

namespace ballast::output {

using namespace ballast::sim;

std::string sample_svg(const World& w, int width_px, const std::string& title) {
  struct Poly {
    double depth;
    std::vector<std::pair<double, double>> p;
    double shade;
    bool plate;
  };
  std::vector<Poly> polys;
  double xmin = 1e300, xmax = -1e300, zmin = 1e300, zmax = -1e300;
  const Vec3 light = Vec3(-0.4, 0.8, 0.45).normalized();
  for (size_t i = 0; i < w.bodies.size(); ++i) {
    const Body& b = w.bodies[i];
    if (b.facet) continue;
    const Placement& pl = w.placements[i];
    const auto& shape = b.shape->local;
    for (int f = 0; f < shape.num_faces(); ++f) {
      const Vec3 n = pl.planes[f].n;
      if (n.y() >= 0.0) continue;  // the viewer looks along +y
      Poly poly;
      poly.depth = 0.0;
      for (int v : shape.face(f)) {
        const Vec3& x = pl.vertices[v];
        poly.p.push_back({x.x(), x.z()});
        poly.depth += x.y();
        xmin = std::min(xmin, x.x());
        xmax = std::max(xmax, x.x());
        zmin = std::min(zmin, x.z());
        zmax = std::max(zmax, x.z());
      }
      poly.depth /= static_cast<double>(shape.face(f).size());
      poly.shade = 0.35 + 0.65 * std::abs(n.dot(light));
      poly.plate = b.kind == BodyKind::driven;
      polys.push_back(std::move(poly));
    }
  }
  std::sort(polys.begin(), polys.end(), [](const Poly& a, const Poly& b) { return a.depth > b.depth; });
  if (polys.empty()) return "<p>(no bodies)</p>";
  const double sx = xmax - xmin, sz = zmax - zmin, scale = width_px / sx;
  const int height_px = static_cast<int>(std::ceil(sz * scale));
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_px << "\" height=\"" << height_px
    << "\" viewBox=\"0 0 " << width_px << ' ' << height_px << "\" role=\"img\" aria-label=\"" << report::html_escape(title)
    << "\">";
  for (const Poly& p : polys) {
    const int g = static_cast<int>(std::clamp(p.shade, 0.0, 1.0) * 200.0);
    o << "<polygon fill=\"rgb(" << (p.plate ? g / 2 : g) << ',' << (p.plate ? g / 2 : g * 95 / 100) << ','
      << (p.plate ? g : g * 85 / 100) << ")\" stroke=\"#333\" stroke-width=\"0.3\" points=\"";
    for (auto [x, z] : p.p) o << (x - xmin) * scale << ',' << (zmax - z) * scale << ' ';
    o << "\"/>";
  }
  o << "</svg>";
  return o.str();
}

}  // namespace ballast::output
