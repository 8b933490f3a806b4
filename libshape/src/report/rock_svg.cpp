#include "ballast/shape/report/rock_svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace ballast::report {

Mat3 default_view() {
  // Turn 35 degrees about the vertical, then tip 25 degrees toward the viewer.
  const Mat3 yaw = Eigen::AngleAxisd(35.0 * M_PI / 180.0, Vec3::UnitY()).toRotationMatrix();
  const Mat3 tilt = Eigen::AngleAxisd(25.0 * M_PI / 180.0, Vec3::UnitX()).toRotationMatrix();
  return tilt * yaw;
}

std::string rock_svg(const ConvexPolyhedron& rock, int size_px, const Mat3& view, const std::string& base_color) {
  unsigned r0 = 0xa8, g0 = 0x9f, b0 = 0x91;
  if (base_color.size() == 7 && base_color[0] == '#')
    std::sscanf(base_color.c_str() + 1, "%02x%02x%02x", &r0, &g0, &b0);
  std::vector<Vec3> q;
  double reach = 0.0;
  for (const Vec3& v : rock.vertices()) {
    q.push_back(view * (v - rock.centroid()));
    reach = std::max(reach, q.back().norm());
  }
  const double scale = reach > 0 ? 0.46 * size_px / reach : 1.0, half = 0.5 * size_px;
  const Vec3 light = Vec3(-0.45, 0.6, 0.66).normalized();
  struct Face {
    double depth;
    int f;
    double shade;
  };
  std::vector<Face> visible;
  for (int f = 0; f < rock.num_faces(); ++f) {
    const Vec3 n = view * rock.planes()[f].n;
    if (n.z() <= 1e-12) continue;  // turned away: hidden behind the front faces of a convex body
    double depth = 0.0;
    for (int v : rock.face(f)) depth += q[v].z();
    depth /= static_cast<double>(rock.face(f).size());
    visible.push_back({depth, f, 0.38 + 0.62 * std::max(0.0, n.dot(light))});
  }
  std::sort(visible.begin(), visible.end(), [](const Face& a, const Face& b) { return a.depth < b.depth; });
  std::string out;
  char buf[160];
  std::snprintf(
      buf, sizeof buf,
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" role=\"img\">",
      size_px, size_px, size_px, size_px);
  out += buf;
  out += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>";
  for (const Face& face : visible) {
    const auto channel = [&](unsigned c) { return std::min(255, static_cast<int>(std::lround(c * face.shade))); };
    std::snprintf(buf, sizeof buf,
                  "<polygon fill=\"#%02x%02x%02x\" stroke=\"#3a3a3a\" stroke-width=\"0.7\" "
                  "stroke-linejoin=\"round\" points=\"",
                  channel(r0), channel(g0), channel(b0));
    out += buf;
    for (int v : rock.face(face.f)) {
      std::snprintf(buf, sizeof buf, "%.2f,%.2f ", half + scale * q[v].x(), half - scale * q[v].y());
      out += buf;
    }
    out.back() = '"';
    out += "/>";
  }
  out += "</svg>";
  return out;
}

}  // namespace ballast::report
