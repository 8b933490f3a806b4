#include "ballast/shape/shape_stats/shape_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ballast {

Vec3 principal_extents(const ConvexPolyhedron& rock) {
  const Mat3& axes = rock.mass().principal_axes;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& v : rock.vertices()) {
    const Vec3 q = axes.transpose() * v;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  Vec3 e = hi - lo;
  std::sort(e.data(), e.data() + 3, std::greater<double>());
  return e;
}

void ShapeStatistics::add(const ConvexPolyhedron& rock) {
  faces.push_back(rock.num_faces());
  vertices.push_back(rock.num_vertices());
  const double area = rock.surface_area();
  const auto& idx = rock.face_indices();
  const auto& start = rock.face_start();
  const auto& nb = rock.face_neighbours();
  const auto& v = rock.vertices();
  for (int f = 0; f < rock.num_faces(); ++f) {
    face_area_fractions.push_back(rock.face_area(f) / area);
    const int n = start[f + 1] - start[f];
    for (int k = 0; k < n; ++k) {
      const Vec3& prev = v[idx[start[f] + (k + n - 1) % n]];
      const Vec3& here = v[idx[start[f] + k]];
      const Vec3& next = v[idx[start[f] + (k + 1) % n]];
      const Vec3 a = prev - here, b = next - here;
      face_angles_rad.push_back(std::atan2(a.cross(b).norm(), a.dot(b)));
      // Each edge once: from the face with the smaller index.
      const int g = nb[start[f] + k];
      if (g > f) {
        const Vec3& n1 = rock.planes()[f].n;
        const Vec3& n2 = rock.planes()[g].n;
        dihedral_angles_rad.push_back(M_PI - std::atan2(n1.cross(n2).norm(), n1.dot(n2)));
      }
    }
  }
  const Vec3 e = principal_extents(rock);
  elongation.push_back(e(1) / e(0));
  flatness.push_back(e(2) / e(1));
}

ShapeStatistics shape_statistics(std::span<const ConvexPolyhedron> rocks) {
  ShapeStatistics s;
  for (const auto& r : rocks) s.add(r);
  return s;
}

double ks_distance(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) return 1.0;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  size_t i = 0, j = 0;
  double d = 0.0;
  while (i < a.size() && j < b.size()) {
    // Step past every copy of the smaller value in both samples (ties matter for counts).
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] == x) ++i;
    while (j < b.size() && b[j] == x) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / na - static_cast<double>(j) / nb));
  }
  return d;
}

std::vector<StatisticDistance> statistic_distances(const ShapeStatistics& a, const ShapeStatistics& b) {
  return {{"faces", ks_distance(a.faces, b.faces)},
          {"vertices", ks_distance(a.vertices, b.vertices)},
          {"face_area_fraction", ks_distance(a.face_area_fractions, b.face_area_fractions)},
          {"face_angle", ks_distance(a.face_angles_rad, b.face_angles_rad)},
          {"dihedral_angle", ks_distance(a.dihedral_angles_rad, b.dihedral_angles_rad)},
          {"elongation", ks_distance(a.elongation, b.elongation)},
          {"flatness", ks_distance(a.flatness, b.flatness)}};
}

}  // namespace ballast
