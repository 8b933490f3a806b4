#include "ballast/shape/scan/fidelity.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace ballast::scan {
namespace {

double point_segment_distance2(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((x - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - x).squaredNorm();
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5); squared distance.
double point_triangle_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return (a + v * ab - p).squaredNorm();
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return (a + w * ac - p).squaredNorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (b + w * (c - b) - p).squaredNorm();
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0))
    return std::min(
        {point_segment_distance2(p, a, b), point_segment_distance2(p, b, c), point_segment_distance2(p, a, c)});
  const double v = vb / denom, w = vc / denom;
  return (a + ab * v + ac * w - p).squaredNorm();
}

// The planes of a polyhedron with many faces (a scan's hull has hundreds to thousands) grouped by normal
// direction, with an upper bound of the signed distance over each group, so that a point's largest
// signed distance needs only the groups that can hold it: the same value as the plain maximum, bit for
// bit, since the planes it evaluates are evaluated as there.
class PlaneGroups {
 public:
  explicit PlaneGroups(const ConvexPolyhedron& p) : p_(p) {
    // A cube map of the normals, g x g cells per side, about kPerGroup planes per group.
    constexpr int kPerGroup = 16;
    const int g = std::max(1, static_cast<int>(std::sqrt(p.num_faces() / (6.0 * kPerGroup))));
    std::vector<std::vector<int>> members(6 * g * g);
    for (int f = 0; f < p.num_faces(); ++f) {
      const Vec3& n = p.planes()[f].n;
      int axis = 0;
      for (int i = 1; i < 3; ++i)
        if (std::abs(n(i)) > std::abs(n(axis))) axis = i;
      auto bin = [&](int i) {
        return std::clamp(static_cast<int>((n((axis + i) % 3) / std::abs(n(axis)) + 1) * 0.5 * g), 0, g - 1);
      };
      members[((2 * axis + (n(axis) < 0 ? 1 : 0)) * g + bin(1)) * g + bin(2)].push_back(f);
    }
    double largest = 0;
    for (const Plane& pl : p.planes()) largest = std::max(largest, std::abs(pl.d));
    // Rounding of the bounds (coordinates and offsets of size `largest`) is far below this.
    margin_ = 1e-12 *
              (largest + p.bounds().hi.cwiseAbs().maxCoeff() + p.bounds().lo.cwiseAbs().maxCoeff() + p.length_scale());
    for (auto& planes : members) {
      if (planes.empty()) continue;
      Group group;
      Vec3 sum = Vec3::Zero();
      for (int f : planes) {
        sum += p.planes()[f].n;
        group.centre += p.vertices()[p.face(f)[0]];
      }
      group.direction = sum.normalized();
      group.centre /= static_cast<double>(planes.size());
      group.offset = std::numeric_limits<double>::infinity();
      for (int f : planes) {
        const Plane& pl = p.planes()[f];
        group.spread = std::max(group.spread, (pl.n - group.direction).norm());
        group.offset = std::min(group.offset, pl.d - pl.n.dot(group.centre));
      }
      group.planes = std::move(planes);
      groups_.push_back(std::move(group));
    }
  }

  // max over the planes of n.x - d. With a group's centre c (near its faces), y = x - c and
  // e = d - n.c, n.x - d = n.y - e, and n.y <= direction.y + spread |y| over the group.
  double max_signed_distance(const Vec3& x) const {
    bound_.resize(groups_.size());
    for (size_t g = 0; g < groups_.size(); ++g) {
      const Vec3 y = x - groups_[g].centre;
      bound_[g] = groups_[g].direction.dot(y) + groups_[g].spread * y.norm() - groups_[g].offset + margin_;
    }
    double smax = -std::numeric_limits<double>::infinity();
    while (true) {
      size_t next = 0;
      for (size_t g = 1; g < groups_.size(); ++g)
        if (bound_[g] > bound_[next]) next = g;
      if (!(bound_[next] > smax)) break;
      for (int f : groups_[next].planes) smax = std::max(smax, p_.planes()[f].signed_distance(x));
      bound_[next] = -std::numeric_limits<double>::infinity();
    }
    return smax;
  }

 private:
  struct Group {
    Vec3 centre = Vec3::Zero(), direction = Vec3::Zero();
    double offset = 0, spread = 0;
    std::vector<int> planes;
  };
  const ConvexPolyhedron& p_;
  double margin_ = 0;
  std::vector<Group> groups_;
  mutable std::vector<double> bound_;
};

// Polyhedra with more faces than this go through PlaneGroups; below, the plain loop is as fast.
constexpr int kGroupedPlanesFrom = 64;

double distance_to_boundary(const ConvexPolyhedron& p, const Vec3& x, const PlaneGroups* groups) {
  double smax = -std::numeric_limits<double>::infinity();
  if (groups)
    smax = groups->max_signed_distance(x);
  else
    for (const Plane& pl : p.planes()) smax = std::max(smax, pl.signed_distance(x));
  if (smax <= 0) return -smax;
  // Outside: the nearest boundary point lies on a face whose plane x is in front of.
  double best2 = std::numeric_limits<double>::infinity();
  for (int f = 0; f < p.num_faces(); ++f) {
    const Plane& pl = p.planes()[f];
    const double s = pl.signed_distance(x);
    if (s <= 0) continue;
    const Vec3 q = x - s * pl.n;
    const auto face = p.face(f);
    bool inside = true;
    for (size_t i = 0; i < face.size() && inside; ++i) {
      const Vec3& a = p.vertices()[face[i]];
      const Vec3& b = p.vertices()[face[(i + 1) % face.size()]];
      inside = (b - a).cross(q - a).dot(pl.n) >= 0;
    }
    if (inside) {
      best2 = std::min(best2, s * s);
      continue;
    }
    for (size_t i = 0; i < face.size(); ++i)
      best2 =
          std::min(best2, point_segment_distance2(x, p.vertices()[face[i]], p.vertices()[face[(i + 1) % face.size()]]));
  }
  return std::sqrt(best2);
}

}  // namespace

double distance_to_boundary(const ConvexPolyhedron& p, const Vec3& x) { return distance_to_boundary(p, x, nullptr); }

namespace {

std::vector<double> scan_vertex_weights(const TriangleMesh& scan) {
  std::vector<double> weight(scan.vertices.size(), scan.is_point_cloud() ? 1.0 : 0.0);
  for (size_t t = 0; t < scan.triangles.size(); ++t) {
    const double a = 0.5 * scan.triangle_normal_area2(static_cast<int>(t)).norm() / 3.0;
    for (int v : scan.triangles[t]) weight[v] += a;
  }
  return weight;
}

// Scan to polyhedron, weighted by the area around each vertex.
Fidelity scan_to_polyhedron(const TriangleMesh& scan, const std::vector<double>& weight, const ConvexPolyhedron& poly) {
  Fidelity f;
  std::optional<PlaneGroups> groups;
  if (poly.num_faces() > kGroupedPlanesFrom) groups.emplace(poly);
  double sum_w = 0, sum_wd2 = 0;
  for (size_t v = 0; v < scan.vertices.size(); ++v) {
    if (weight[v] <= 0) continue;
    const double d = distance_to_boundary(poly, scan.vertices[v], groups ? &*groups : nullptr);
    sum_w += weight[v];
    sum_wd2 += weight[v] * d * d;
    f.scan_to_poly_max = std::max(f.scan_to_poly_max, d);
  }
  f.rms = sum_w > 0 ? std::sqrt(sum_wd2 / sum_w) : 0.0;
  f.hausdorff = f.scan_to_poly_max;
  return f;
}

}  // namespace

ScanSurface::ScanSurface(const TriangleMesh& mesh) : scan_(mesh), weight_(scan_vertex_weights(mesh)) {
  const Aabb box = mesh.bounds();
  const size_t n = mesh.is_point_cloud() ? mesh.vertices.size() : mesh.triangles.size();
  // About four elements per occupied cell: the cell is twice the spacing of the elements over the
  // surface (mesh area, or the box's surface for a cloud), with at most 8M cells in all.
  const Vec3 size = box.size().cwiseMax(Vec3::Constant(1e-12 * box.diagonal() + 1e-300));
  double area = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    area += 0.5 * mesh.triangle_normal_area2(static_cast<int>(t)).norm();
  if (mesh.is_point_cloud()) area = 2 * (size.x() * size.y() + size.y() * size.z() + size.z() * size.x());
  cell_ = 2.0 * std::sqrt(area / std::max<size_t>(1, n));
  cell_ = std::max({cell_, std::cbrt(size.prod() / 8e6), box.diagonal() / 1000.0});
  origin_ = box.lo;
  for (int i = 0; i < 3; ++i) dims_[i] = std::max(1, static_cast<int>(size(i) / cell_) + 1);
  start_.assign(static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
  // Two passes (count, fill) for a compact layout.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int> fill;
    if (pass == 1) {
      for (size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
      items_.resize(start_.back());
      fill.assign(start_.begin(), start_.end() - 1);
    }
    for (size_t e = 0; e < n; ++e) {
      Vec3 lo, hi;
      if (mesh.is_point_cloud()) {
        lo = hi = mesh.vertices[e];
      } else {
        const Triangle& t = mesh.triangles[e];
        lo = mesh.vertices[t[0]].cwiseMin(mesh.vertices[t[1]]).cwiseMin(mesh.vertices[t[2]]);
        hi = mesh.vertices[t[0]].cwiseMax(mesh.vertices[t[1]]).cwiseMax(mesh.vertices[t[2]]);
      }
      const auto a = coords(lo), b = coords(hi);
      for (int z = a[2]; z <= b[2]; ++z)
        for (int y = a[1]; y <= b[1]; ++y)
          for (int x = a[0]; x <= b[0]; ++x) {
            const size_t c = index(x, y, z);
            if (pass == 0)
              ++start_[c + 1];
            else
              items_[fill[c]++] = static_cast<int>(e);
          }
    }
  }
}

double ScanSurface::distance(const Vec3& p) const { return distance_beyond(p, -1.0); }

double ScanSurface::distance_beyond(const Vec3& p, double floor) const {
  const auto c = coords(p);
  const double floor2 = floor < 0 ? -1.0 : floor * floor;
  // Distance from p to the outside of its cell's neighbourhood of radius r bounds what a farther shell
  // can hold.
  double best2 = std::numeric_limits<double>::infinity();
  const int max_r = std::max({dims_[0], dims_[1], dims_[2]});
  for (int r = 0; r <= max_r; ++r) {
    for (int z = c[2] - r; z <= c[2] + r; ++z)
      for (int y = c[1] - r; y <= c[1] + r; ++y) {
        // Only the shell: inner rows visit their two ends.
        const bool full_row = std::abs(z - c[2]) == r || std::abs(y - c[1]) == r;
        for (int x = c[0] - r; x <= c[0] + r; x += full_row || r == 0 ? 1 : 2 * r) {
          if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) continue;
          const size_t cell = index(x, y, z);
          for (int k = start_[cell]; k < start_[cell + 1]; ++k) best2 = std::min(best2, distance2(p, items_[k]));
          if (best2 <= floor2) return std::sqrt(best2);
        }
      }
    // Everything not yet visited lies beyond the shell: at least r cells away from p's cell.
    const double reach = r * cell_;
    if (best2 <= reach * reach) break;
  }
  return std::sqrt(best2);
}

std::array<int, 3> ScanSurface::coords(const Vec3& p) const {
  std::array<int, 3> c;
  for (int i = 0; i < 3; ++i)
    c[i] = std::clamp(static_cast<int>(std::floor((p(i) - origin_(i)) / cell_)), 0, dims_[i] - 1);
  return c;
}

double ScanSurface::distance2(const Vec3& p, int e) const {
  if (scan_.is_point_cloud()) return (scan_.vertices[e] - p).squaredNorm();
  const Triangle& t = scan_.triangles[e];
  return point_triangle_distance2(p, scan_.vertices[t[0]], scan_.vertices[t[1]], scan_.vertices[t[2]]);
}

Fidelity measure_fidelity(const TriangleMesh& scan, const ConvexPolyhedron& poly, int poly_samples) {
  if (poly_samples <= 0) return scan_to_polyhedron(scan, scan_vertex_weights(scan), poly);
  return measure_fidelity(ScanSurface(scan), poly, poly_samples);
}

Fidelity measure_fidelity(const ScanSurface& surface, const ConvexPolyhedron& poly, int poly_samples) {
  Fidelity f = scan_to_polyhedron(surface.scan(), surface.vertex_weights(), poly);
  if (poly_samples <= 0) return f;
  // Polyhedron to scan: each face fan-triangulated, each triangle sampled on a barycentric lattice with
  // a density proportional to its area. Only the maximum is kept, so a sample that the scan comes
  // within the running maximum of needs no exact distance.
  const double per_area = poly_samples / poly.surface_area();
  for (int fc = 0; fc < poly.num_faces(); ++fc) {
    const auto face = poly.face(fc);
    const Vec3& a = poly.vertices()[face[0]];
    for (size_t i = 1; i + 1 < face.size(); ++i) {
      const Vec3& b = poly.vertices()[face[i]];
      const Vec3& c = poly.vertices()[face[i + 1]];
      const double area = 0.5 * (b - a).cross(c - a).norm();
      const int k = std::max(1, static_cast<int>(std::sqrt(2.0 * area * per_area)));
      for (int u = 0; u <= k; ++u)
        for (int w = 0; u + w <= k; ++w) {
          const Vec3 x = a + (b - a) * (static_cast<double>(u) / k) + (c - a) * (static_cast<double>(w) / k);
          f.poly_to_scan_max = std::max(f.poly_to_scan_max, surface.distance_beyond(x, f.poly_to_scan_max));
        }
    }
  }
  f.hausdorff = std::max(f.scan_to_poly_max, f.poly_to_scan_max);
  return f;
}

}  // namespace ballast::scan
