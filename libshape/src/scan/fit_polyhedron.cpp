#include "ballast/shape/scan/fit_polyhedron.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace ballast::scan {
namespace {

PlaneMoments sample_moments(const TriangleMesh& mesh, size_t s) {
  PlaneMoments m;
  if (mesh.is_point_cloud()) {
    const Vec3& c = mesh.vertices[s];
    m.weight = 1;
    m.sum = c;
    m.second = c * c.transpose();
    m.normal_sum = mesh.normals.empty() ? Vec3::Zero() : mesh.normals[s];
    return m;
  }
  const Triangle& f = mesh.triangles[s];
  const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &d = mesh.vertices[f[2]];
  const Vec3 n2 = (b - a).cross(d - a);
  const double w = 0.5 * n2.norm();
  const Vec3 sv = a + b + d;
  m.weight = w;
  m.sum = w * sv / 3.0;
  m.second = w / 12.0 * (a * a.transpose() + b * b.transpose() + d * d.transpose() + sv * sv.transpose());
  m.normal_sum = 0.5 * n2;
  return m;
}

Vec3 sample_point(const TriangleMesh& mesh, size_t s) {
  return mesh.is_point_cloud() ? mesh.vertices[s] : mesh.triangle_centroid(static_cast<int>(s));
}

// The input plane that made each face of p (faces carry the planes exactly as given).
std::vector<int> face_sources(const ConvexPolyhedron& p, const std::vector<FittedPlane>& planes) {
  std::vector<int> source(p.num_faces(), -1);
  for (int f = 0; f < p.num_faces(); ++f) {
    double best = -2;
    const Vec3 c = p.vertices()[p.face(f)[0]];
    for (size_t i = 0; i < planes.size(); ++i) {
      const double score = planes[i].plane.n.dot(p.planes()[f].n) - std::abs(planes[i].plane.signed_distance(c)) / p.length_scale();
      if (score > best) {
        best = score;
        source[f] = static_cast<int>(i);
      }
    }
  }
  return source;
}

std::vector<Plane> plain(const std::vector<FittedPlane>& planes) {
  std::vector<Plane> out;
  for (const auto& p : planes) out.push_back(p.plane);
  return out;
}

}  // namespace

// Closes the fitted planes into a polyhedron (support planes where they leave it open), refines them
// over the cells when `refine` is given, then prunes small faces and extra faces.
FitResult close_and_prune(const TriangleMesh& mesh, const Segmentation* refine, std::vector<FittedPlane> planes,
                          const FitParams& params, double keep_distance, FitResult result) {
  // Support planes, used only if the fitted planes leave the shape open: 26 directions (faces, edges and
  // corners of a cube) in the principal frame of the scan's vertices, at the vertices' extreme.
  auto support_planes = [&]() {
    Vec3 mean = Vec3::Zero();
    for (const Vec3& v : mesh.vertices) mean += v;
    mean /= static_cast<double>(mesh.vertices.size());
    Mat3 cov = Mat3::Zero();
    for (const Vec3& v : mesh.vertices) cov += (v - mean) * (v - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
    const Mat3 axes = eig.eigenvectors();
    std::vector<FittedPlane> out;
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z) {
          if (!x && !y && !z) continue;
          const Vec3 n = (axes * Vec3(x, y, z)).normalized();
          double d = -std::numeric_limits<double>::infinity();
          for (const Vec3& v : mesh.vertices) d = std::max(d, n.dot(v));
          FittedPlane fp;
          fp.plane = {n, d};
          fp.support = true;
          out.push_back(fp);
        }
    return out;
  };
  auto build = [&](std::vector<FittedPlane>& ps) -> std::optional<ConvexPolyhedron> {
    if (ps.size() < 4) return std::nullopt;
    try {
      return ConvexPolyhedron::from_halfspaces(plain(ps));
    } catch (const GeometryError&) {
      return std::nullopt;
    }
  };
  std::optional<ConvexPolyhedron> poly = build(planes);
  bool have_support = false;
  if (!poly) {
    auto extra = support_planes();
    planes.insert(planes.end(), extra.begin(), extra.end());
    have_support = true;
    poly = build(planes);
    if (!poly) throw GeometryError("the fitted planes and the scan's support planes do not bound a polyhedron");
  }
  // Refinement over the cells, Lloyd style (as in variational shape approximation, with the convex
  // shape's own partition): each cell goes to the face whose plane it is farthest in front of (for a
  // convex body that is the face it lies on), if its normal agrees and it is near that plane; each plane
  // is refitted to its cells. Then cells no plane explains, if they form a planar patch of a useful
  // size, seed a new plane (a face the growing merged into a neighbour across a shallow edge).
  if (refine) {
    const Segmentation& seg = *refine;
    const std::vector<FittedPlane> before_refinement = planes;
    const int nc = static_cast<int>(seg.cells.size());
    const double cos_assign = std::cos(35.0 * M_PI / 180.0);
    const double min_new_weight = std::max(params.min_face_fraction, 0.004) * seg.total_weight;
    std::vector<int> assigned(nc, -1);
    auto assign_and_refit = [&]() {
      for (int c = 0; c < nc; ++c) {
        const Vec3 m = seg.cells[c].mean();
        int best = -1;
        double best_s = -std::numeric_limits<double>::infinity();
        for (size_t f = 0; f < planes.size(); ++f) {
          if (planes[f].support) continue;
          const double sd = planes[f].plane.signed_distance(m);
          if (sd > best_s) {
            best_s = sd;
            best = static_cast<int>(f);
          }
        }
        assigned[c] = -1;
        if (best < 0) continue;
        if (seg.cell_normal[c].dot(planes[best].plane.n) < cos_assign || std::abs(best_s) > keep_distance) continue;
        assigned[c] = best;
      }
      std::vector<PlaneMoments> acc(planes.size());
      for (int c = 0; c < nc; ++c)
        if (assigned[c] >= 0) acc[assigned[c]].add(seg.cells[c]);
      // Near-coplanar pairs (one face split by a hole, or found twice) become one plane again.
      const double cos_merge = std::cos(params.merge_angle_deg * M_PI / 180.0);
      for (size_t i = 0; i < planes.size(); ++i) {
        if (planes[i].support || acc[i].weight <= 0) continue;
        for (size_t j = i + 1; j < planes.size(); ++j) {
          if (planes[j].support || acc[j].weight <= 0) continue;
          if (planes[i].plane.n.dot(planes[j].plane.n) <= cos_merge) continue;
          const double di = std::abs(planes[i].plane.signed_distance(acc[j].mean()));
          const double dj = std::abs(planes[j].plane.signed_distance(acc[i].mean()));
          if (std::max(di, dj) > 2.0 * seg.distance) continue;
          acc[i].add(acc[j]);
          acc[j] = PlaneMoments();
          planes[i].plane = acc[i].fit();
        }
      }
      std::vector<FittedPlane> next;
      for (size_t f = 0; f < planes.size(); ++f) {
        if (planes[f].support) {
          next.push_back(planes[f]);
          continue;
        }
        if (acc[f].weight <= 0) continue;  // a plane that explains nothing goes
        FittedPlane fp;
        fp.plane = acc[f].fit(&fp.rms);
        fp.weight = acc[f].weight;
        next.push_back(fp);
      }
      planes = std::move(next);
    };
    for (int round = 0; round < 4; ++round) {
      for (int lloyd = 0; lloyd < 3; ++lloyd) assign_and_refit();
      assign_and_refit();  // leaves `assigned` consistent with the final planes
      // Unexplained cells: grow patches among them.
      std::vector<int> patch(nc, -1);
      std::vector<FittedPlane> added;
      const double cos_grow = std::cos(15.0 * M_PI / 180.0);
      std::vector<int> stack;
      for (int seed = 0; seed < nc; ++seed) {
        if (assigned[seed] >= 0 || patch[seed] >= 0) continue;
        PlaneMoments pm = seg.cells[seed];
        Vec3 n = seg.cell_normal[seed];
        patch[seed] = seed;
        stack.assign(1, seed);
        std::vector<int> members_here{seed};
        while (!stack.empty()) {
          const int c = stack.back();
          stack.pop_back();
          for (int k = seg.cell_neighbour_start[c]; k < seg.cell_neighbour_start[c + 1]; ++k) {
            const int j = seg.cell_neighbours[k];
            if (assigned[j] >= 0 || patch[j] >= 0 || seg.cell_normal[j].dot(n) < cos_grow) continue;
            patch[j] = seed;
            pm.add(seg.cells[j]);
            members_here.push_back(j);
            stack.push_back(j);
          }
        }
        if (pm.weight < min_new_weight || members_here.size() < 4) continue;
        double rms = 0;
        FittedPlane fp;
        fp.plane = pm.fit(&rms);
        if (rms > keep_distance) continue;  // not planar: a rounded corner or a crease, not a face
        fp.rms = rms;
        fp.weight = pm.weight;
        added.push_back(fp);
      }
      if (added.empty()) break;
      planes.insert(planes.end(), added.begin(), added.end());
    }
    std::optional<ConvexPolyhedron> refined = build(planes);
    if (!refined && !have_support) {
      auto extra = support_planes();
      planes.insert(planes.end(), extra.begin(), extra.end());
      have_support = true;
      refined = build(planes);
    }
    if (refined) poly = std::move(refined);
    else planes = before_refinement;  // keep the unrefined fit rather than none
  }

  // Keep only the planes that make faces, then drop small faces one at a time (smallest first; dropping
  // one enlarges its neighbours), then the smallest until at most max_faces remain.
  auto prune_redundant = [&]() {
    const std::vector<int> source = face_sources(*poly, planes);
    std::vector<FittedPlane> used;
    for (int f = 0; f < poly->num_faces(); ++f) used.push_back(planes[source[f]]);
    planes = std::move(used);
  };
  prune_redundant();
  // Faces the scan does not support: a plane whose face has few samples near it (under 30 % of its area
  // in cells within the keep distance and facing the same way) was fitted to a hole's rim or a chamfer;
  // drop such faces, the least supported first, while the shape stays closed.
  if (refine) {
    for (int guard = 0; guard < 8; ++guard) {
      std::vector<double> support(poly->num_faces(), 0.0);
      for (size_t c = 0; c < refine->cells.size(); ++c) {
        const Vec3 m = refine->cells[c].mean();
        int best = 0;
        double best_s = -std::numeric_limits<double>::infinity();
        for (int f = 0; f < poly->num_faces(); ++f) {
          const double sd = poly->planes()[f].signed_distance(m);
          if (sd > best_s) {
            best_s = sd;
            best = f;
          }
        }
        if (std::abs(best_s) <= keep_distance && refine->cell_normal[c].dot(poly->planes()[best].n) > 0.8)
          support[best] += refine->cells[c].weight;
      }
      // Also faces narrower than a surfel cell (mean width 2 A / perimeter): the scan cannot resolve a
      // face that narrow, so it is the chamfer its triangles cut along a sharp edge.
      int worst = -1;
      double worst_ratio = 0.3;
      for (int f = 0; f < poly->num_faces(); ++f) {
        if (planes[f].support) continue;
        const auto face = poly->face(f);
        double perimeter = 0;
        for (size_t i = 0; i < face.size(); ++i)
          perimeter += (poly->vertices()[face[(i + 1) % face.size()]] - poly->vertices()[face[i]]).norm();
        const double width = 2.0 * poly->face_area(f) / perimeter;
        const double ratio = std::min(support[f] / poly->face_area(f), width < refine->cell ? 0.0 : 1.0);
        if (ratio < worst_ratio) {
          worst_ratio = ratio;
          worst = f;
        }
      }
      if (worst < 0) break;
      std::vector<FittedPlane> fewer = planes;
      fewer.erase(fewer.begin() + worst);
      std::optional<ConvexPolyhedron> next = build(fewer);
      if (!next) break;
      ++result.dropped_small;
      planes = std::move(fewer);
      poly = std::move(next);
      prune_redundant();
    }
  }
  while (true) {
    int smallest = -1;
    double area = std::numeric_limits<double>::infinity();
    for (int f = 0; f < poly->num_faces(); ++f)
      if (poly->face_area(f) < area) {
        area = poly->face_area(f);
        smallest = f;
      }
    const bool too_small = area < params.min_face_fraction * poly->surface_area();
    const bool too_many = poly->num_faces() > params.max_faces;
    if (!too_small && !too_many) break;
    std::vector<FittedPlane> fewer = planes;
    fewer.erase(fewer.begin() + smallest);
    std::optional<ConvexPolyhedron> next = build(fewer);
    if (!next && !have_support) {
      auto extra = support_planes();
      fewer.insert(fewer.end(), extra.begin(), extra.end());
      have_support = true;
      next = build(fewer);
    }
    if (!next) {
      result.warnings.push_back("could not drop a face of " + std::to_string(area / poly->surface_area() * 100) +
                                " % of the surface without opening the shape");
      break;
    }
    (too_small ? result.dropped_small : result.dropped_for_max)++;
    planes = std::move(fewer);
    poly = std::move(next);
    prune_redundant();
  }
  for (const auto& p : planes) result.support_planes += p.support ? 1 : 0;
  if (result.support_planes)
    result.warnings.push_back(std::to_string(result.support_planes) +
                              " faces are support planes of the scan (no planar region found there)");
  result.polyhedron = std::move(*poly);
  result.planes = std::move(planes);
  return result;
}

FitResult fit_polyhedron(const TriangleMesh& mesh, const Segmentation& seg, const FitParams& params) {
  FitResult result;
  result.regions = static_cast<int>(seg.regions.size());
  const size_t samples = seg.sample_cell.size();
  const int nr = static_cast<int>(seg.regions.size());
  // Samples per region.
  std::vector<std::vector<int>> members(nr);
  for (size_t s = 0; s < samples; ++s) {
    const int r = seg.cell_region[seg.sample_cell[s]];
    if (r >= 0) members[r].push_back(static_cast<int>(s));
  }
  // Robust refit: twice, keep the samples within trim_sigmas noise rms (at least the segmentation's
  // distance) of the current plane and facing the same way.
  const double keep_distance = std::max(params.trim_sigmas * seg.noise, 0.5 * seg.distance);
  std::vector<PlaneMoments> moments(nr);
  std::vector<FittedPlane> planes;
  for (int r = 0; r < nr; ++r) {
    Plane plane = seg.regions[r].plane;
    PlaneMoments kept = seg.regions[r].moments;
    for (int iteration = 0; iteration < 2; ++iteration) {
      PlaneMoments next;
      for (int s : members[r]) {
        const PlaneMoments m = sample_moments(mesh, s);
        if (std::abs(plane.signed_distance(sample_point(mesh, s))) > keep_distance) continue;
        if (!mesh.is_point_cloud() && m.normal_sum.dot(plane.n) <= 0) continue;
        next.add(m);
      }
      if (next.weight <= 0.3 * kept.weight) break;
      kept = next;
      plane = kept.fit();
    }
    moments[r] = kept;
    FittedPlane fp;
    fp.plane = kept.fit(&fp.rms);
    fp.weight = kept.weight;
    planes.push_back(fp);
  }
  // Merge near-coplanar planes, the closest pair first: the angle is small and each region's centroid
  // lies near the other's plane.
  const double cos_merge = std::cos(params.merge_angle_deg * M_PI / 180.0);
  std::vector<char> alive(planes.size(), 1);
  while (true) {
    int bi = -1, bj = -1;
    double best = cos_merge;
    for (size_t i = 0; i < planes.size(); ++i) {
      if (!alive[i]) continue;
      for (size_t j = i + 1; j < planes.size(); ++j) {
        if (!alive[j]) continue;
        const double c = planes[i].plane.n.dot(planes[j].plane.n);
        if (c <= best) continue;
        const double di = std::abs(planes[i].plane.signed_distance(moments[j].mean()));
        const double dj = std::abs(planes[j].plane.signed_distance(moments[i].mean()));
        if (std::max(di, dj) > 2.0 * seg.distance) continue;
        best = c;
        bi = static_cast<int>(i);
        bj = static_cast<int>(j);
      }
    }
    if (bi < 0) break;
    moments[bi].add(moments[bj]);
    planes[bi].plane = moments[bi].fit(&planes[bi].rms);
    planes[bi].weight = moments[bi].weight;
    alive[bj] = 0;
    ++result.merged;
  }
  {
    std::vector<FittedPlane> kept;
    for (size_t i = 0; i < planes.size(); ++i)
      if (alive[i]) kept.push_back(planes[i]);
    planes = std::move(kept);
  }

  return close_and_prune(mesh, &seg, std::move(planes), params, keep_distance, std::move(result));
}



double explained_fraction(const Segmentation& seg, const ConvexPolyhedron& poly) {
  double explained = 0, total = 0;
  for (size_t c = 0; c < seg.cells.size(); ++c) {
    const Vec3 m = seg.cells[c].mean();
    int best = 0;
    double best_s = -std::numeric_limits<double>::infinity();
    for (int f = 0; f < poly.num_faces(); ++f) {
      const double sd = poly.planes()[f].signed_distance(m);
      if (sd > best_s) {
        best_s = sd;
        best = f;
      }
    }
    total += seg.cells[c].weight;
    if (std::abs(best_s) <= seg.distance && seg.cell_normal[c].dot(poly.planes()[best].n) > 0.9) explained += seg.cells[c].weight;
  }
  return total > 0 ? explained / total : 0.0;
}

FitResult fit_polyhedron_by_clustering(const TriangleMesh& mesh, const Segmentation& seg, const FitParams& params) {
  // Samples: the triangles (or points) themselves up to 200k, else the segmentation's cells (coarse
  // scans would otherwise have too few cells for 40 planes).
  std::vector<PlaneMoments> own;
  std::vector<Vec3> own_normal;
  const size_t n_samples = seg.sample_cell.size();
  if (n_samples <= 200000) {
    for (size_t s = 0; s < n_samples; ++s) {
      own.push_back(sample_moments(mesh, s));
      const double len = own.back().normal_sum.norm();
      if (!(own.back().weight > 0)) {
        own.pop_back();
        continue;
      }
      own_normal.push_back(len > 0 ? Vec3(own.back().normal_sum / len) : Vec3::UnitZ());
    }
  }
  const std::vector<PlaneMoments>& cells = own.empty() ? seg.cells : own;
  const std::vector<Vec3>& cell_normal = own.empty() ? seg.cell_normal : own_normal;
  const int nc = static_cast<int>(cells.size());
  if (nc < 8) throw GeometryError("too few surface cells to cluster into planes");
  // Seeds: farthest-point sampling of the normals, from the heaviest cell.
  std::vector<int> seeds;
  int first = 0;
  for (int c = 1; c < nc; ++c)
    if (cells[c].weight > cells[first].weight) first = c;
  seeds.push_back(first);
  std::vector<double> closest(nc, 2.0);
  const int k = std::min(params.max_faces, nc / 2);
  while (static_cast<int>(seeds.size()) < k) {
    const Vec3& n = cell_normal[seeds.back()];
    int far = -1;
    double far_value = -1;
    for (int c = 0; c < nc; ++c) {
      closest[c] = std::min(closest[c], 1.0 - cell_normal[c].dot(n));
      if (closest[c] > far_value) {
        far_value = closest[c];
        far = c;
      }
    }
    if (far_value < 1e-6) break;
    seeds.push_back(far);
  }
  std::vector<Plane> planes;
  for (int s : seeds) {
    const Vec3 n = cell_normal[s];
    double d = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < nc; ++c) d = std::max(d, n.dot(cells[c].mean()));
    planes.push_back({n, d});
  }
  for (int iteration = 0; iteration < 20; ++iteration) {
    std::vector<PlaneMoments> acc(planes.size());
    for (int c = 0; c < nc; ++c) {
      const Vec3 m = cells[c].mean();
      int best = 0;
      double best_s = -std::numeric_limits<double>::infinity();
      for (size_t f = 0; f < planes.size(); ++f) {
        const double sd = planes[f].signed_distance(m);
        if (sd > best_s) {
          best_s = sd;
          best = static_cast<int>(f);
        }
      }
      acc[best].add(cells[c]);
    }
    std::vector<Plane> next;
    for (size_t f = 0; f < planes.size(); ++f) {
      if (acc[f].weight <= 0) continue;
      Plane p = acc[f].fit();
      // A cluster too small for a stable direction keeps its own; a fit that turned inward is refused.
      if (p.n.dot(planes[f].n) < 0.5) p = {planes[f].n, planes[f].n.dot(acc[f].mean())};
      next.push_back(p);
    }
    planes = std::move(next);
  }
  FitResult result;
  result.regions = static_cast<int>(planes.size());
  std::vector<FittedPlane> fitted;
  for (const Plane& p : planes) {
    FittedPlane fp;
    fp.plane = p;
    fitted.push_back(fp);
  }
  return close_and_prune(mesh, nullptr, std::move(fitted), params, 0.0, std::move(result));
}

}  // namespace ballast::scan
