#include "ballast/shape/scan/convert_scan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "ballast/shape/io/io_error.h"
#include "ballast/shape/scan/fidelity.h"
#include "ballast/shape/scan/fit_polyhedron.h"
#include "ballast/shape/scan/read_mesh.h"
#include "ballast/shape/scan/read_point_cloud.h"
#include "ballast/shape/scan/repair_mesh.h"
#include "ballast/shape/scan/segment_planes.h"

namespace ballast::scan {
namespace {

std::string fmt(double x, int digits = 3) {
  std::ostringstream s;
  s.precision(digits);
  s << x;
  return s.str();
}

// The first, coarsest segmentation angle, and the step and number of finer tries: 15 degrees is the angle
// the synthetic-scan bars (exact face counts) were met with; six tries end at 3.6 degrees, a bound on
// the time a rock may take.
constexpr double kFirstAngleDeg = 15;
constexpr double kAngleStep = 0.75;
constexpr int kAngleTries = 6;
// A region fit is doubtful (a rough or rounded rock, for which clustering fits better) if it needed
// support planes, its planes explain under 60 % of the surface, or it outgrew the hull by more than
// rounding and a plane's noise could: 0.1 %.
constexpr double kMinExplained = 0.6;
constexpr double kDoubtfulHullGrowth = 1.001;
// A candidate is within the hull up to rounding of the volumes.
constexpr double kHullVolumeSlack = 1 + 1e-9;
// Plane counts tried by the clustering fit, coarse to fine (and max_faces itself, last): its result
// does not grow steadily with the count (a plane can settle across a dent), so each is measured.
constexpr int kClusterLadder[] = {6, 8, 10, 12, 14, 16, 20, 24, 28, 32, 36, 40};
// Above this many triangles (or points) the plane counts are tried on the segmentation's cells (a few
// thousand, 0.05 r_eq across) instead: a dozen clusterings of every triangle of a 25k-triangle scan take
// longer than a conversion may (0.2 s); on the shared stones the cells give the same rms within 3 % and
// the same face count within 2.
constexpr size_t kMaxLadderSamples = 6000;

struct Candidate {
  FitResult fit;
  double rms = 0;              // scan to polyhedron, metres
  double angle_deg = 0;        // of its segmentation
  double cell = 0, noise = 0;  // of its segmentation
  double explained = 1;        // share of the surface its planes explain
  int planes_clustered = 0;    // 0: region growing
  bool inside_hull = false;
};

struct Fitting {
  const TriangleMesh& mesh;
  const ScanSurface& surface;
  const ConvexPolyhedron& hull;
  SegmentParams segment;
  FitParams fit;
};

struct Selection {
  Candidate best;
  std::string rule;       // "fidelity" (default), "tolerance" or "angle"
  double target_rms = 0;  // metres
  bool target_met = false;
  int candidates = 0;
};

Candidate measured(const Fitting& f, FitResult fit, const Segmentation& seg, double angle_deg, int planes_clustered) {
  Candidate c;
  c.rms = measure_fidelity(f.surface, fit.polyhedron, 0).rms;
  c.inside_hull = fit.polyhedron.volume() <= kHullVolumeSlack * f.hull.volume();
  c.fit = std::move(fit);
  c.angle_deg = angle_deg;
  c.cell = seg.cell;
  c.noise = seg.noise;
  c.explained = explained_fraction(seg, c.fit.polyhedron);
  c.planes_clustered = planes_clustered;
  return c;
}

bool doubtful(const Candidate& c, const ConvexPolyhedron& hull) {
  return c.fit.support_planes > 0 || c.explained < kMinExplained ||
         c.fit.polyhedron.volume() > kDoubtfulHullGrowth * hull.volume();
}

double rms_rel(const Candidate& c) { return c.rms / c.fit.polyhedron.r_eq(); }

// One segmentation at `angle`: the region fit, or for a doubtful one the clustering into max_faces planes
// if that is closer to the scan without exceeding the hull.
Candidate fit_at_angle(const Fitting& f, double angle, int& count) {
  SegmentParams sp = f.segment;
  sp.angle_deg = angle;
  const Segmentation seg = segment_planes(f.mesh, sp);
  Candidate region = measured(f, fit_polyhedron(f.mesh, seg, f.fit), seg, angle, 0);
  ++count;
  if (!doubtful(region, f.hull)) return region;
  try {
    Candidate clustered = measured(f, fit_polyhedron_by_clustering(f.mesh, seg, f.fit), seg, angle, f.fit.max_faces);
    ++count;
    const bool region_fits = region.fit.polyhedron.volume() <= kDoubtfulHullGrowth * f.hull.volume();
    const bool cluster_fits = clustered.fit.polyhedron.volume() <= kDoubtfulHullGrowth * f.hull.volume();
    if ((cluster_fits && !region_fits) || (cluster_fits == region_fits && rms_rel(clustered) < rms_rel(region))) {
      clustered.explained = region.explained;
      return clustered;
    }
  } catch (const GeometryError&) {
    // keep the region fit
  }
  return region;
}

// --angle alone: that one segmentation. --tolerance: finer segmentations until the rms reaches it, the
// closest fit if none does.
Selection select_by_option(const Fitting& f, const ConvertOptions& options) {
  Selection s;
  s.rule = options.tolerance ? "tolerance" : "angle";
  double angle = options.angle_deg.value_or(kFirstAngleDeg);
  bool have = false;
  for (int attempt = 0; attempt < (options.tolerance ? kAngleTries : 1); ++attempt) {
    Candidate c = fit_at_angle(f, angle, s.candidates);
    if (!have || c.rms < s.best.rms) {
      s.best = std::move(c);
      have = true;
    }
    if (options.tolerance && rms_rel(s.best) <= *options.tolerance) break;
    angle *= kAngleStep;
  }
  if (options.tolerance) {
    s.target_rms = *options.tolerance * s.best.fit.polyhedron.r_eq();
    s.target_met = rms_rel(s.best) <= *options.tolerance;
  }
  return s;
}

// The default: the coarsest candidate within the hull whose rms is at most the hull's and
// kDefaultToleranceRel of r_eq. Region fits from kFirstAngleDeg down; at the first doubtful one
// (a rough rock) the clustering fits from few planes to max_faces instead, and no finer segmentation
// (on such rocks its regions are not faces). The closest candidate within the hull if none qualifies.
Selection select_by_fidelity(const Fitting& f, double hull_rms) {
  Selection s;
  s.rule = "fidelity";
  std::vector<Candidate> pool;
  auto target = [&](const Candidate& c) { return std::min(hull_rms, kDefaultToleranceRel * c.fit.polyhedron.r_eq()); };
  auto qualifies = [&](const Candidate& c) { return c.inside_hull && c.rms <= target(c); };
  bool ladder_done = false;
  // Clustering fits from few planes to max_faces, until one qualifies.
  auto try_clustering = [&](const Segmentation& seg, double angle, double explained) {
    ladder_done = true;
    const ClusterSamples samples = cluster_samples(f.mesh, seg, kMaxLadderSamples);
    std::vector<int> counts;
    for (int k : kClusterLadder)
      if (k < f.fit.max_faces) counts.push_back(k);
    counts.push_back(f.fit.max_faces);
    for (int k : counts) {
      FitParams fp = f.fit;
      fp.max_faces = k;
      try {
        pool.push_back(measured(f, fit_polyhedron_by_clustering(f.mesh, samples, fp), seg, angle, k));
      } catch (const GeometryError&) {
        continue;
      }
      pool.back().explained = explained;
      if ((s.target_met = qualifies(pool.back()))) return;
    }
  };
  std::optional<Segmentation> first;
  double angle = kFirstAngleDeg;
  for (int attempt = 0; attempt < kAngleTries && !s.target_met; ++attempt, angle *= kAngleStep) {
    SegmentParams sp = f.segment;
    sp.angle_deg = angle;
    const Segmentation seg = segment_planes(f.mesh, sp);
    try {
      pool.push_back(measured(f, fit_polyhedron(f.mesh, seg, f.fit), seg, angle, 0));
    } catch (const GeometryError&) {
      // Regions that even the support planes cannot close: the clustering fits are the candidates.
      try_clustering(seg, angle, 0.0);
      break;
    }
    if ((s.target_met = qualifies(pool.back()))) break;
    if (attempt == 0) first = seg;
    if (!doubtful(pool.back(), f.hull)) continue;
    try_clustering(seg, angle, pool.back().explained);
    break;
  }
  // Planar all through but never as close as the hull (a clean cloud of a polyhedral rock, whose hull
  // is nearly exact): the clustering fits too, on the first segmentation.
  if (!s.target_met && !ladder_done && first) try_clustering(*first, kFirstAngleDeg, pool.front().explained);
  if (pool.empty()) throw GeometryError("neither the planar regions nor clustered planes bound a polyhedron");
  s.candidates = static_cast<int>(pool.size());
  if (s.target_met) {
    s.best = std::move(pool.back());
  } else {
    size_t best = 0;
    for (size_t i = 1; i < pool.size(); ++i)
      if (pool[i].inside_hull > pool[best].inside_hull ||
          (pool[i].inside_hull == pool[best].inside_hull && pool[i].rms < pool[best].rms))
        best = i;
    s.best = std::move(pool[best]);
  }
  s.target_rms = target(s.best);
  return s;
}

}  // namespace

ConvertResult convert_scan(const std::string& path, const ConvertOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.units != "m" && options.units != "mm" && options.units != "auto")
    throw io::IoError("units: expected m, mm or auto, got '" + options.units + "'");
  ReadResult read = read_scan_file(path);
  std::vector<std::string> warnings = read.warnings;
  TriangleMesh& mesh = read.mesh;
  nlohmann::json rec;
  rec["input"] = path;
  rec["format"] = read.format;
  const bool cloud = mesh.is_point_cloud();
  MeshReport report;
  CloudCleaning cleaning;
  size_t outlier_warning_at = 0;
  if (!cloud) {
    if (!read.welded) weld_by_position(mesh);
    try {
      report = repair_and_orient(mesh);
    } catch (const GeometryError& e) {
      throw io::IoError(path + ": " + e.what());
    }
    rec["triangles"] = report.triangles;
    rec["points"] = nullptr;
    if (report.degenerate_removed)
      warnings.push_back(std::to_string(report.degenerate_removed) + " degenerate triangles removed");
    if (report.duplicates_removed)
      warnings.push_back(std::to_string(report.duplicates_removed) + " duplicate triangles removed");
    if (report.flipped)
      warnings.push_back(std::to_string(report.flipped) + " triangles re-oriented to agree with their neighbours");
    if (report.holes)
      warnings.push_back("open mesh: " + std::to_string(report.holes) + " holes (" +
                         std::to_string(report.boundary_edges) + " boundary edges)");
    if (report.nonmanifold_edges) warnings.push_back(std::to_string(report.nonmanifold_edges) + " non-manifold edges");
    if (report.components > 1)
      warnings.push_back(std::to_string(report.components) + " separate pieces; fitted as one rock");
  } else {
    rec["triangles"] = nullptr;
    const size_t before = mesh.vertices.size();
    if (before < 20)
      throw io::IoError(path + ": " + std::to_string(before) + " points, expected at least 20 for a point cloud");
    cleaning = clean_point_cloud(mesh);
    rec["points"] = mesh.vertices.size();
    rec["outliers_removed"] = cleaning.removed;
    outlier_warning_at = warnings.size();  // the warning names their distances, known in r_eq once fitted
  }
  rec["holes"] = cloud ? nlohmann::json(nullptr) : nlohmann::json(report.holes);
  rec["nonmanifold_edges"] = cloud ? nlohmann::json(nullptr) : nlohmann::json(report.nonmanifold_edges);
  rec["closed"] = !cloud && report.closed;

  // Units: a ballast rock is 10-200 mm across, so a diagonal above 2 in the file's unit cannot be metres.
  const double diagonal = mesh.bounds().diagonal();
  if (!(diagonal > 0) || !std::isfinite(diagonal))
    throw io::IoError(path + ": all points coincide, expected a rock with extent");
  std::string units = options.units;
  bool inferred = false;
  if (units == "auto") {
    inferred = true;
    units = diagonal > 2.0 ? "mm" : "m";
    if (units == "mm")
      warnings.push_back("units inferred: bounding-box diagonal " + fmt(diagonal) + " > 2, read as millimetres");
  }
  const double scale = units == "mm" ? 1e-3 : 1.0;
  const double diagonal_m = diagonal * scale;
  if (diagonal_m > 1.0)
    warnings.push_back("implausible size: " + fmt(diagonal_m) +
                       " m across for a ballast rock; is the unit wrong? (--units mm)");
  else if (diagonal_m < 0.002)
    warnings.push_back("implausible size: " + fmt(diagonal_m * 1e3) +
                       " mm across for a ballast rock; is the unit wrong? (--units m)");
  rec["units"] = units;
  rec["units_inferred"] = inferred;
  for (Vec3& v : mesh.vertices) v *= scale;

  ConvexPolyhedron hull;
  try {
    hull = ConvexPolyhedron::from_points(mesh.vertices);
  } catch (const GeometryError& e) {
    throw io::IoError(path + ": the scan has no volume (" + e.what() + ")");
  }
  const double volume_scan_m3 = std::abs(report.signed_volume) * scale * scale * scale;
  // The enclosed volume is meaningful without boundary edges; a few non-manifold edges (fins, doubled
  // sheets) change it little, so they do not withhold it.
  const bool closed = !cloud && report.boundary_edges == 0;
  rec["volume_scan_m3"] = closed ? nlohmann::json(volume_scan_m3) : nlohmann::json(nullptr);
  rec["volume_hull_m3"] = hull.volume();
  rec["convexity"] = closed ? nlohmann::json(volume_scan_m3 / hull.volume()) : nlohmann::json(nullptr);
  // The size scale for every threshold: r_eq of the scan if closed, else of its hull.
  const double r_eq_scale = closed ? std::cbrt(3.0 * volume_scan_m3 / (4.0 * M_PI)) : hull.r_eq();

  // Candidate fits, measured against the scan; the hull's figures are the reference.
  const ScanSurface surface(mesh);
  const Fidelity hull_fid = measure_fidelity(surface, hull);
  SegmentParams sp;
  sp.r_eq = r_eq_scale;
  sp.min_region_fraction = std::min(0.002, 0.5 * options.min_face_fraction);
  FitParams fp;
  fp.max_faces = options.max_faces;
  fp.min_face_fraction = options.min_face_fraction;
  const Fitting fitting{mesh, surface, hull, sp, fp};
  Selection chosen = options.tolerance || options.angle_deg ? select_by_option(fitting, options)
                                                            : select_by_fidelity(fitting, hull_fid.rms);
  Candidate& best = chosen.best;
  if (best.planes_clustered > 0)
    best.fit.warnings.push_back("few planar regions (" + fmt(best.explained * 100, 2) +
                                " % of the surface): planes clustered over the whole surface");
  const Fidelity best_fid = measure_fidelity(surface, best.fit.polyhedron);  // both ways, for the chosen fit only
  const ConvexPolyhedron& poly = best.fit.polyhedron;
  const double r_eq = poly.r_eq();
  if (chosen.rule == "tolerance" && !chosen.target_met)
    warnings.push_back("tolerance " + fmt(*options.tolerance) + " not reached: rms_rel " + fmt(best_fid.rms / r_eq) +
                       " with at most " + std::to_string(options.max_faces) + " faces");
  for (const auto& w : best.fit.warnings) warnings.push_back(w);
  if (chosen.rule == "fidelity" && !chosen.target_met)
    warnings.push_back("rms_rel " + fmt(best_fid.rms / r_eq) + " misses the target " + fmt(chosen.target_rms / r_eq) +
                       " (the lower of the convex hull's " + fmt(hull_fid.rms / r_eq) + " and the tolerance " +
                       fmt(kDefaultToleranceRel) + "): no fit with at most " + std::to_string(options.max_faces) +
                       " faces reaches it");
  else if (best_fid.rms > hull_fid.rms)
    warnings.push_back("rms_rel " + fmt(best_fid.rms / r_eq) + " is worse than the scan's convex hull's " +
                       fmt(hull_fid.rms / r_eq));
  if (hull.volume() > 0 && poly.volume() > kDoubtfulHullGrowth * hull.volume())
    warnings.push_back("the polyhedron is larger than the scan's convex hull (" + fmt(poly.volume() / hull.volume()) +
                       "x)");
  if (cloud) {
    std::vector<double> far = cleaning.removed_distance;
    for (double& d : far) d *= scale / r_eq;
    std::sort(far.begin(), far.end());
    rec["outlier_distance_rel"] =
        far.empty() ? nlohmann::json(nullptr)
                    : nlohmann::json({{"min", far.front()}, {"median", far[far.size() / 2]}, {"max", far.back()}});
    if (cleaning.removed)
      warnings.insert(warnings.begin() + static_cast<std::ptrdiff_t>(outlier_warning_at),
                      std::to_string(cleaning.removed) + " outlier points removed, " +
                          (far.empty() ? std::string("")
                                       : fmt(far.front(), 2) + "-" + fmt(far.back(), 2) + " r_eq (median " +
                                             fmt(far[far.size() / 2], 2) + ") ") +
                          "from the rest of the cloud");
  }

  rec["faces"] = poly.num_faces();
  rec["vertices"] = poly.num_vertices();
  rec["volume_poly_m3"] = poly.volume();
  rec["surface_poly_m2"] = poly.surface_area();
  rec["r_eq_m"] = r_eq;
  rec["hausdorff_rel"] = best_fid.hausdorff / r_eq;
  rec["rms_rel"] = best_fid.rms / r_eq;
  rec["scan_to_poly_max_rel"] = best_fid.scan_to_poly_max / r_eq;
  rec["poly_to_scan_max_rel"] = best_fid.poly_to_scan_max / r_eq;
  nlohmann::json plane_rms = nlohmann::json::array();
  for (const auto& p : best.fit.planes)
    plane_rms.push_back(p.support ? nlohmann::json(nullptr) : nlohmann::json(p.rms / r_eq));
  rec["plane_rms_rel"] = plane_rms;
  rec["segmentation"] = {{"regions", best.fit.regions},
                         {"merged", best.fit.merged},
                         {"dropped_small", best.fit.dropped_small},
                         {"dropped_for_max_faces", best.fit.dropped_for_max},
                         {"support_planes", best.fit.support_planes},
                         {"cell_m", best.cell},
                         {"noise_rel", best.noise / r_eq},
                         {"angle_deg", best.angle_deg},
                         {"planes_clustered",
                          best.planes_clustered > 0 ? nlohmann::json(best.planes_clustered) : nlohmann::json(nullptr)}};
  rec["hull_rms_rel"] = hull_fid.rms / r_eq;
  rec["hull_hausdorff_rel"] = hull_fid.hausdorff / r_eq;
  rec["selection"] = {
      {"rule", chosen.rule},
      {"target_rms_rel", chosen.rule == "angle" ? nlohmann::json(nullptr) : nlohmann::json(chosen.target_rms / r_eq)},
      {"target_met", chosen.rule == "angle" ? nlohmann::json(nullptr) : nlohmann::json(chosen.target_met)},
      {"candidates", chosen.candidates}};
  ConvertResult out;
  rec["warnings"] = warnings;
  rec["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.polyhedron = poly;
  out.scan = std::move(mesh);
  out.hull = std::move(hull);
  out.record = std::move(rec);
  return out;
}

}  // namespace ballast::scan
