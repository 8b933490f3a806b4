#include "ballast/shape/scan/fit_polyhedron.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace ballast::scan {
namespace {

// ---- Thresholds; lengths are relative to the segmentation's distance or noise, areas to the surface ----

// Robust refit of a region's plane: the first plane is pulled by the edge and corner samples the growing
// took in; one refit without them lands on the face, a second catches those the first still leaned to.
constexpr int kRefitPasses = 2;
// A pass that would keep no more than this share of the region's weight is not trimming edge samples but
// losing the face (a curved region no plane fits): the previous plane stays.
constexpr double kMinKeptShare = 0.3;
// Floor of the keep distance, in segmentation distances: on a noise-free scan trim_sigmas * noise is
// about zero and would trim every sample.
constexpr double kMinKeepDistances = 0.5;
// Two planes are one face if each one's samples lie within this many segmentation distances of the
// other's plane: the growing accepts cells one distance off a plane, so two halves of one face, each
// fitted with its own tilt, can be twice that apart.
constexpr double kMergeDistances = 2.0;

// Refinement over the cells. The assignment picks a cell's face by position (farthest in front); the
// angle only refuses cells that are not on that face at all (rounded corners, the far side of a thin
// rock), so it is generous: border cells whose mean normal a neighbouring face tilts still count.
constexpr double kAssignAngleDeg = 35;
// Rounds of (Lloyd sweeps, then new planes from what no plane explains): a bound; each round lets the
// faces hidden behind the previous round's planes surface.
constexpr int kRefineRounds = 4;
// Assignment and refit alternate; the planes start at the regions' least-squares planes and settle in a
// few sweeps. The last sweep's assignment says which cells are left unexplained.
constexpr int kLloydSweepsPerRound = 4;
// A patch of unexplained cells grows over neighbours within this angle of its seed's normal: the
// segmentation's default growing angle, so that a patch is what the growing would have made a region.
constexpr double kPatchAngleDeg = 15;
// Three cell centroids always lie on a plane; the fourth is the first test of planarity.
constexpr int kMinPatchCells = 4;
// Floor (share of the surface) of a new face from a patch when --min-face-fraction is set lower:
// smaller patches of unexplained cells are corners and edge strips, not faces.
constexpr double kMinPatchFraction = 0.004;

// Dropping faces the scan does not support: a cell supports the face it is assigned to if its normal is
// within acos(0.8) = 37 degrees of the face's (as generous as the assignment).
constexpr double kSupportMinCos = 0.8;
// A face whose area is covered less than this by supporting cells is mostly extrapolated, fitted to a
// hole's rim or a chamfer; a real face is covered but for the strips along its edges.
constexpr double kMinSupportedShare = 0.3;
// A bound on the passes (each recomputes the support); a rock with more unsupported faces is rough, and
// the clustering fit is the one for it.
constexpr int kMaxUnsupportedDrops = 8;

// explained_fraction measures how planar the surface is, so a cell must face its face more closely than
// the assignment asks: within acos(0.9) = 26 degrees.
constexpr double kExplainedMinCos = 0.9;

// Clustering fit: up to this many samples, the triangles (or points) themselves are clustered; beyond,
// 20 sweeps over them all would be slow and the cells are many enough for max_faces planes.
constexpr size_t kMaxClusterSamples = 200000;
constexpr int kMinClusterCells = 8;  // fewer cannot make a closed polyhedron's worth of planes
constexpr int kClusterSweeps = 20;   // a bound; the clusters of a rounded rock settle well before
// A refit that turned a plane more than 60 degrees from its previous direction comes from a cluster too
// small or too curved for a stable direction (or turned inward): the old direction is kept.
constexpr double kMinClusterTurnCos = 0.5;
// Seeding stops when every normal lies within this (1 - cos, about 0.08 degrees) of a seed's.
constexpr double kMinSeedSpread = 1e-6;

double cos_deg(double deg) { return std::cos(deg * M_PI / 180.0); }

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
      const double score =
          planes[i].plane.n.dot(p.planes()[f].n) - std::abs(planes[i].plane.signed_distance(c)) / p.length_scale();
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

std::vector<char> support_mask(const std::vector<FittedPlane>& planes) {
  std::vector<char> mask;
  for (const auto& p : planes) mask.push_back(p.support ? 1 : 0);
  return mask;
}

// Whether two planes with their samples' moments are one face: within the merge angle, and each one's
// samples near the other's plane.
bool same_face(const Plane& a, const PlaneMoments& a_samples, const Plane& b, const PlaneMoments& b_samples,
               double cos_merge, double max_offset) {
  if (a.n.dot(b.n) <= cos_merge) return false;
  const double da = std::abs(a.signed_distance(b_samples.mean()));
  const double db = std::abs(b.signed_distance(a_samples.mean()));
  return std::max(da, db) <= max_offset;
}

// The samples (triangles or points) of each region.
std::vector<std::vector<int>> region_members(const Segmentation& seg) {
  std::vector<std::vector<int>> members(seg.regions.size());
  for (size_t s = 0; s < seg.sample_cell.size(); ++s) {
    const int r = seg.cell_region[seg.sample_cell[s]];
    if (r >= 0) members[r].push_back(static_cast<int>(s));
  }
  return members;
}

// A region's samples without those farther than keep_distance from its plane or facing away, refitted
// kRefitPasses times.
PlaneMoments trimmed_region_moments(const TriangleMesh& mesh, const Region& region, const std::vector<int>& members,
                                    double keep_distance) {
  Plane plane = region.plane;
  PlaneMoments kept = region.moments;
  for (int pass = 0; pass < kRefitPasses; ++pass) {
    PlaneMoments next;
    for (int s : members) {
      const PlaneMoments m = sample_moments(mesh, s);
      if (std::abs(plane.signed_distance(sample_point(mesh, s))) > keep_distance) continue;
      if (!mesh.is_point_cloud() && m.normal_sum.dot(plane.n) <= 0) continue;
      next.add(m);
    }
    if (next.weight <= kMinKeptShare * kept.weight) break;
    kept = next;
    plane = kept.fit();
  }
  return kept;
}

// Merges near-coplanar planes, the closest pair (in angle) first, until none is left; returns the count.
int merge_coplanar_planes(std::vector<FittedPlane>& planes, std::vector<PlaneMoments>& moments, double cos_merge,
                          double max_offset) {
  int merged = 0;
  std::vector<char> alive(planes.size(), 1);
  while (true) {
    int bi = -1, bj = -1;
    double best = cos_merge;
    for (size_t i = 0; i < planes.size(); ++i) {
      if (!alive[i]) continue;
      for (size_t j = i + 1; j < planes.size(); ++j) {
        if (!alive[j]) continue;
        const double c = planes[i].plane.n.dot(planes[j].plane.n);
        if (c <= best || !same_face(planes[i].plane, moments[i], planes[j].plane, moments[j], cos_merge, max_offset))
          continue;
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
    ++merged;
  }
  std::vector<FittedPlane> kept;
  for (size_t i = 0; i < planes.size(); ++i)
    if (alive[i]) kept.push_back(planes[i]);
  planes = std::move(kept);
  return merged;
}

// One Lloyd sweep: every cell to the plane that explains it, every plane refitted to its cells (support
// planes stay), near-coplanar pairs merged again (one face split by a hole, or found twice), planes that
// explain nothing dropped. Returns the assignment it made (indices into the planes before the sweep).
std::vector<int> assign_and_refit(const Segmentation& seg, const FitParams& params, double keep_distance,
                                  std::vector<FittedPlane>& planes) {
  const int nc = static_cast<int>(seg.cells.size());
  const std::vector<Plane> candidates = plain(planes);
  const std::vector<char> skip = support_mask(planes);
  const double cos_assign = cos_deg(kAssignAngleDeg);
  std::vector<int> assigned(nc, -1);
  for (int c = 0; c < nc; ++c)
    assigned[c] =
        explaining_plane(candidates, seg.cells[c].mean(), seg.cell_normal[c], keep_distance, cos_assign, &skip);
  std::vector<PlaneMoments> acc(planes.size());
  for (int c = 0; c < nc; ++c)
    if (assigned[c] >= 0) acc[assigned[c]].add(seg.cells[c]);
  const double cos_merge = cos_deg(params.merge_angle_deg);
  for (size_t i = 0; i < planes.size(); ++i) {
    if (planes[i].support || acc[i].weight <= 0) continue;
    for (size_t j = i + 1; j < planes.size(); ++j) {
      if (planes[j].support || acc[j].weight <= 0) continue;
      if (!same_face(planes[i].plane, acc[i], planes[j].plane, acc[j], cos_merge, kMergeDistances * seg.distance))
        continue;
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
    if (acc[f].weight <= 0) continue;
    FittedPlane fp;
    fp.plane = acc[f].fit(&fp.rms);
    fp.weight = acc[f].weight;
    next.push_back(fp);
  }
  planes = std::move(next);
  return assigned;
}

// New planes from the cells no plane explains: patches grown over neighbours facing like their seed,
// kept if big enough and planar (rms within keep_distance; else a rounded corner or a crease).
std::vector<FittedPlane> planes_of_unexplained_patches(const Segmentation& seg, const std::vector<int>& assigned,
                                                       double min_weight, double keep_distance) {
  const int nc = static_cast<int>(seg.cells.size());
  const double cos_grow = cos_deg(kPatchAngleDeg);
  std::vector<int> patch(nc, -1), stack;
  std::vector<FittedPlane> added;
  for (int seed = 0; seed < nc; ++seed) {
    if (assigned[seed] >= 0 || patch[seed] >= 0) continue;
    PlaneMoments pm = seg.cells[seed];
    const Vec3 n = seg.cell_normal[seed];
    patch[seed] = seed;
    stack.assign(1, seed);
    int cells = 1;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      for (int k = seg.cell_neighbour_start[c]; k < seg.cell_neighbour_start[c + 1]; ++k) {
        const int j = seg.cell_neighbours[k];
        if (assigned[j] >= 0 || patch[j] >= 0 || seg.cell_normal[j].dot(n) < cos_grow) continue;
        patch[j] = seed;
        pm.add(seg.cells[j]);
        ++cells;
        stack.push_back(j);
      }
    }
    if (pm.weight < min_weight || cells < kMinPatchCells) continue;
    FittedPlane fp;
    fp.plane = pm.fit(&fp.rms);
    if (fp.rms > keep_distance) continue;
    fp.weight = pm.weight;
    added.push_back(fp);
  }
  return added;
}

// Mean width of face f (2 area / perimeter).
double face_width(const ConvexPolyhedron& poly, int f) {
  const auto face = poly.face(f);
  double perimeter = 0;
  for (size_t i = 0; i < face.size(); ++i)
    perimeter += (poly.vertices()[face[(i + 1) % face.size()]] - poly.vertices()[face[i]]).norm();
  return 2.0 * poly.face_area(f) / perimeter;
}

}  // namespace

PlaneChoice farthest_in_front(std::span<const Plane> planes, const Vec3& x, const std::vector<char>* skip) {
  PlaneChoice choice;
  for (size_t i = 0; i < planes.size(); ++i) {
    if (skip && (*skip)[i]) continue;
    const double sd = planes[i].signed_distance(x);
    if (sd > choice.signed_distance) {
      choice.signed_distance = sd;
      choice.plane = static_cast<int>(i);
    }
  }
  return choice;
}

int explaining_plane(std::span<const Plane> planes, const Vec3& x, const Vec3& normal, double max_distance,
                     double min_cos, const std::vector<char>* skip) {
  const PlaneChoice choice = farthest_in_front(planes, x, skip);
  if (choice.plane < 0) return -1;
  if (std::abs(choice.signed_distance) > max_distance || normal.dot(planes[choice.plane].n) < min_cos) return -1;
  return choice.plane;
}

std::vector<FittedPlane> fit_region_planes(const TriangleMesh& mesh, const Segmentation& seg, const FitParams& params,
                                           double keep_distance, int& merged) {
  const std::vector<std::vector<int>> members = region_members(seg);
  std::vector<PlaneMoments> moments;
  std::vector<FittedPlane> planes;
  for (size_t r = 0; r < seg.regions.size(); ++r) {
    moments.push_back(trimmed_region_moments(mesh, seg.regions[r], members[r], keep_distance));
    FittedPlane fp;
    fp.plane = moments.back().fit(&fp.rms);
    fp.weight = moments.back().weight;
    planes.push_back(fp);
  }
  merged = merge_coplanar_planes(planes, moments, cos_deg(params.merge_angle_deg), kMergeDistances * seg.distance);
  return planes;
}

std::vector<FittedPlane> scan_support_planes(const TriangleMesh& mesh) {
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
}

std::optional<ConvexPolyhedron> intersect_planes(const std::vector<FittedPlane>& planes) {
  if (planes.size() < 4) return std::nullopt;
  try {
    return ConvexPolyhedron::from_halfspaces(plain(planes));
  } catch (const GeometryError&) {
    return std::nullopt;
  }
}

std::optional<ConvexPolyhedron> close_with_support_planes(const TriangleMesh& mesh, std::vector<FittedPlane>& planes,
                                                          bool& support_added) {
  std::optional<ConvexPolyhedron> poly = intersect_planes(planes);
  if (poly || support_added) return poly;
  const std::vector<FittedPlane> extra = scan_support_planes(mesh);
  planes.insert(planes.end(), extra.begin(), extra.end());
  support_added = true;
  return intersect_planes(planes);
}

void refine_planes_over_cells(const Segmentation& seg, const FitParams& params, double keep_distance,
                              std::vector<FittedPlane>& planes) {
  const double min_patch_weight = std::max(params.min_face_fraction, kMinPatchFraction) * seg.total_weight;
  for (int round = 0; round < kRefineRounds; ++round) {
    std::vector<int> assigned;
    for (int sweep = 0; sweep < kLloydSweepsPerRound; ++sweep)
      assigned = assign_and_refit(seg, params, keep_distance, planes);
    const std::vector<FittedPlane> added =
        planes_of_unexplained_patches(seg, assigned, min_patch_weight, keep_distance);
    if (added.empty()) break;
    planes.insert(planes.end(), added.begin(), added.end());
  }
}

void keep_face_making_planes(const ConvexPolyhedron& poly, std::vector<FittedPlane>& planes) {
  const std::vector<int> source = face_sources(poly, planes);
  std::vector<FittedPlane> used;
  for (int f = 0; f < poly.num_faces(); ++f) used.push_back(planes[source[f]]);
  planes = std::move(used);
}

int drop_unsupported_faces(const Segmentation& seg, double keep_distance, ConvexPolyhedron& poly,
                           std::vector<FittedPlane>& planes) {
  int dropped = 0;
  for (int pass = 0; pass < kMaxUnsupportedDrops; ++pass) {
    std::vector<double> support(poly.num_faces(), 0.0);
    for (size_t c = 0; c < seg.cells.size(); ++c) {
      const int f =
          explaining_plane(poly.planes(), seg.cells[c].mean(), seg.cell_normal[c], keep_distance, kSupportMinCos);
      if (f >= 0) support[f] += seg.cells[c].weight;
    }
    // A face narrower than a surfel cell counts as unsupported: the scan cannot resolve it, so it is the
    // chamfer the scan's triangles cut along a sharp edge.
    int worst = -1;
    double worst_share = kMinSupportedShare;
    for (int f = 0; f < poly.num_faces(); ++f) {
      if (planes[f].support) continue;
      const double share = std::min(support[f] / poly.face_area(f), face_width(poly, f) < seg.cell ? 0.0 : 1.0);
      if (share < worst_share) {
        worst_share = share;
        worst = f;
      }
    }
    if (worst < 0) break;
    std::vector<FittedPlane> fewer = planes;
    fewer.erase(fewer.begin() + worst);
    std::optional<ConvexPolyhedron> next = intersect_planes(fewer);
    if (!next) break;
    ++dropped;
    planes = std::move(fewer);
    poly = std::move(*next);
    keep_face_making_planes(poly, planes);
  }
  return dropped;
}

void drop_small_and_extra_faces(const TriangleMesh& mesh, const FitParams& params, bool& support_added,
                                ConvexPolyhedron& poly, std::vector<FittedPlane>& planes, FitResult& result) {
  while (true) {
    int smallest = -1;
    double area = std::numeric_limits<double>::infinity();
    for (int f = 0; f < poly.num_faces(); ++f)
      if (poly.face_area(f) < area) {
        area = poly.face_area(f);
        smallest = f;
      }
    const bool too_small = area < params.min_face_fraction * poly.surface_area();
    const bool too_many = poly.num_faces() > params.max_faces;
    if (!too_small && !too_many) break;
    std::vector<FittedPlane> fewer = planes;
    fewer.erase(fewer.begin() + smallest);
    std::optional<ConvexPolyhedron> next = close_with_support_planes(mesh, fewer, support_added);
    if (!next) {
      result.warnings.push_back("could not drop a face of " + std::to_string(area / poly.surface_area() * 100) +
                                " % of the surface without opening the shape");
      break;
    }
    (too_small ? result.dropped_small : result.dropped_for_max)++;
    planes = std::move(fewer);
    poly = std::move(*next);
    keep_face_making_planes(poly, planes);
  }
}

FitResult close_and_prune(const TriangleMesh& mesh, const Segmentation* refine, std::vector<FittedPlane> planes,
                          const FitParams& params, double keep_distance, FitResult result) {
  bool support_added = false;
  std::optional<ConvexPolyhedron> poly = close_with_support_planes(mesh, planes, support_added);
  if (!poly) throw GeometryError("the fitted planes and the scan's support planes do not bound a polyhedron");
  if (refine) {
    const std::vector<FittedPlane> before_refinement = planes;
    refine_planes_over_cells(*refine, params, keep_distance, planes);
    std::optional<ConvexPolyhedron> refined = close_with_support_planes(mesh, planes, support_added);
    if (refined)
      poly = std::move(refined);
    else
      planes = before_refinement;  // keep the unrefined fit rather than none
  }
  keep_face_making_planes(*poly, planes);
  if (refine) result.dropped_small += drop_unsupported_faces(*refine, keep_distance, *poly, planes);
  drop_small_and_extra_faces(mesh, params, support_added, *poly, planes, result);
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
  const double keep_distance = std::max(params.trim_sigmas * seg.noise, kMinKeepDistances * seg.distance);
  std::vector<FittedPlane> planes = fit_region_planes(mesh, seg, params, keep_distance, result.merged);
  return close_and_prune(mesh, &seg, std::move(planes), params, keep_distance, std::move(result));
}

double explained_fraction(const Segmentation& seg, const ConvexPolyhedron& poly) {
  double explained = 0, total = 0;
  for (size_t c = 0; c < seg.cells.size(); ++c) {
    total += seg.cells[c].weight;
    if (explaining_plane(poly.planes(), seg.cells[c].mean(), seg.cell_normal[c], seg.distance, kExplainedMinCos) >= 0)
      explained += seg.cells[c].weight;
  }
  return total > 0 ? explained / total : 0.0;
}

ClusterSamples cluster_samples(const TriangleMesh& mesh, const Segmentation& seg, size_t max_samples) {
  // The triangles (or points) themselves, else the segmentation's cells (coarse scans would otherwise
  // have too few cells for max_faces planes).
  ClusterSamples out;
  const size_t n_samples = seg.sample_cell.size();
  if (n_samples <= max_samples) {
    out.moments.reserve(n_samples);
    out.normal.reserve(n_samples);
    for (size_t s = 0; s < n_samples; ++s) {
      const PlaneMoments m = sample_moments(mesh, s);
      if (!(m.weight > 0)) continue;
      const double len = m.normal_sum.norm();
      out.moments.push_back(m);
      out.normal.push_back(len > 0 ? Vec3(m.normal_sum / len) : Vec3::UnitZ());
    }
  }
  if (out.moments.empty()) {
    out.moments = seg.cells;
    out.normal = seg.cell_normal;
  }
  for (const PlaneMoments& m : out.moments) out.mean.push_back(m.mean());
  return out;
}

FitResult fit_polyhedron_by_clustering(const TriangleMesh& mesh, const Segmentation& seg, const FitParams& params) {
  return fit_polyhedron_by_clustering(mesh, cluster_samples(mesh, seg, kMaxClusterSamples), params);
}

FitResult fit_polyhedron_by_clustering(const TriangleMesh& mesh, const ClusterSamples& samples,
                                       const FitParams& params) {
  const std::vector<PlaneMoments>& cells = samples.moments;
  const std::vector<Vec3>& cell_normal = samples.normal;
  const std::vector<Vec3>& cell_mean = samples.mean;
  const int nc = static_cast<int>(cells.size());
  if (nc < kMinClusterCells) throw GeometryError("too few surface cells to cluster into planes");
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
    if (far_value < kMinSeedSpread) break;
    seeds.push_back(far);
  }
  std::vector<Plane> planes;
  for (int s : seeds) {
    const Vec3 n = cell_normal[s];
    double d = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < nc; ++c) d = std::max(d, n.dot(cell_mean[c]));
    planes.push_back({n, d});
  }
  for (int sweep = 0; sweep < kClusterSweeps; ++sweep) {
    std::vector<PlaneMoments> acc(planes.size());
    for (int c = 0; c < nc; ++c) acc[farthest_in_front(planes, cell_mean[c]).plane].add(cells[c]);
    std::vector<Plane> next;
    for (size_t f = 0; f < planes.size(); ++f) {
      if (acc[f].weight <= 0) continue;
      Plane p = acc[f].fit();
      if (p.n.dot(planes[f].n) < kMinClusterTurnCos) p = {planes[f].n, planes[f].n.dot(acc[f].mean())};
      next.push_back(p);
    }
    // Planes that reproduce themselves are a fixed point: every further sweep would give them again.
    const bool settled = next.size() == planes.size() &&
                         std::equal(next.begin(), next.end(), planes.begin(),
                                    [](const Plane& a, const Plane& b) { return a.n == b.n && a.d == b.d; });
    planes = std::move(next);
    if (settled) break;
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
