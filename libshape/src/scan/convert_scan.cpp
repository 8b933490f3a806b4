#include "ballast/shape/scan/convert_scan.h"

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
  if (!cloud) {
    if (!read.welded) weld_by_position(mesh);
    try {
      report = repair_and_orient(mesh);
    } catch (const GeometryError& e) {
      throw io::IoError(path + ": " + e.what());
    }
    rec["triangles"] = report.triangles;
    rec["points"] = nullptr;
    if (report.degenerate_removed) warnings.push_back(std::to_string(report.degenerate_removed) + " degenerate triangles removed");
    if (report.duplicates_removed) warnings.push_back(std::to_string(report.duplicates_removed) + " duplicate triangles removed");
    if (report.flipped) warnings.push_back(std::to_string(report.flipped) + " triangles re-oriented to agree with their neighbours");
    if (report.holes) warnings.push_back("open mesh: " + std::to_string(report.holes) + " holes (" + std::to_string(report.boundary_edges) + " boundary edges)");
    if (report.nonmanifold_edges) warnings.push_back(std::to_string(report.nonmanifold_edges) + " non-manifold edges");
    if (report.components > 1) warnings.push_back(std::to_string(report.components) + " separate pieces; fitted as one rock");
  } else {
    rec["triangles"] = nullptr;
    const size_t before = mesh.vertices.size();
    if (before < 20) throw io::IoError(path + ": " + std::to_string(before) + " points, expected at least 20 for a point cloud");
    const int removed = clean_point_cloud(mesh);
    rec["points"] = mesh.vertices.size();
    rec["outliers_removed"] = removed;
    if (removed) warnings.push_back(std::to_string(removed) + " outlier points removed (statistical outlier removal)");
  }
  rec["holes"] = cloud ? nlohmann::json(nullptr) : nlohmann::json(report.holes);
  rec["nonmanifold_edges"] = cloud ? nlohmann::json(nullptr) : nlohmann::json(report.nonmanifold_edges);
  rec["closed"] = !cloud && report.closed;

  // Units: a ballast rock is 10-200 mm across, so a diagonal above 2 in the file's unit cannot be metres.
  const double diagonal = mesh.bounds().diagonal();
  if (!(diagonal > 0) || !std::isfinite(diagonal)) throw io::IoError(path + ": all points coincide, expected a rock with extent");
  std::string units = options.units;
  bool inferred = false;
  if (units == "auto") {
    inferred = true;
    units = diagonal > 2.0 ? "mm" : "m";
    if (units == "mm") warnings.push_back("units inferred: bounding-box diagonal " + fmt(diagonal) + " > 2, read as millimetres");
  }
  const double scale = units == "mm" ? 1e-3 : 1.0;
  const double diagonal_m = diagonal * scale;
  if (diagonal_m > 1.0)
    warnings.push_back("implausible size: " + fmt(diagonal_m) + " m across for a ballast rock; is the unit wrong? (--units mm)");
  else if (diagonal_m < 0.002)
    warnings.push_back("implausible size: " + fmt(diagonal_m * 1e3) + " mm across for a ballast rock; is the unit wrong? (--units m)");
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

  // Segment and fit; with a tolerance, finer segmentations until the rms reaches it.
  SegmentParams sp;
  sp.r_eq = r_eq_scale;
  sp.angle_deg = options.angle_deg;
  sp.min_region_fraction = std::min(0.002, 0.5 * options.min_face_fraction);
  FitParams fp;
  fp.max_faces = options.max_faces;
  fp.min_face_fraction = options.min_face_fraction;
  std::optional<FitResult> best;
  Fidelity best_fid;
  Segmentation best_seg;
  double best_angle = sp.angle_deg;
  for (int attempt = 0; attempt < (options.tolerance ? 6 : 1); ++attempt) {
    Segmentation seg = segment_planes(mesh, sp);
    FitResult fit = fit_polyhedron(mesh, seg, fp);
    Fidelity fid = measure_fidelity(mesh, fit.polyhedron, 0);
    // A rounded or rough (real) rock: few planar regions, so support planes were needed, the planes
    // explain little of the surface, or the shape outgrew the hull. Then clustering all cells into
    // max_faces planes fits better; keep whichever is closer to the scan without exceeding the hull.
    const double explained = explained_fraction(seg, fit.polyhedron);
    const bool doubtful = fit.support_planes > 0 || explained < 0.6 || fit.polyhedron.volume() > 1.001 * hull.volume();
    if (doubtful) {
      try {
        FitResult clustered = fit_polyhedron_by_clustering(mesh, seg, fp);
        const Fidelity cfid = measure_fidelity(mesh, clustered.polyhedron, 0);
        const bool region_fits_hull = fit.polyhedron.volume() <= 1.001 * hull.volume();
        const bool cluster_fits_hull = clustered.polyhedron.volume() <= 1.001 * hull.volume();
        const bool take = (cluster_fits_hull && !region_fits_hull) ||
                          (cluster_fits_hull == region_fits_hull && cfid.rms / clustered.polyhedron.r_eq() < fid.rms / fit.polyhedron.r_eq());
        if (take) {
          clustered.warnings.push_back("few planar regions (" + fmt(explained * 100, 2) + " % of the surface): planes clustered over the whole surface");
          fit = std::move(clustered);
          fid = cfid;
        }
      } catch (const GeometryError&) {
        // keep the region fit
      }
    }
    const bool better = !best || fid.rms < best_fid.rms;
    if (better) {
      best = std::move(fit);
      best_fid = fid;
      best_seg = std::move(seg);
      best_angle = sp.angle_deg;
    }
    if (options.tolerance && best_fid.rms / best->polyhedron.r_eq() <= *options.tolerance) break;
    sp.angle_deg *= 0.75;
  }
  if (options.tolerance && best_fid.rms / best->polyhedron.r_eq() > *options.tolerance)
    warnings.push_back("tolerance " + fmt(*options.tolerance) + " not reached: rms_rel " + fmt(best_fid.rms / best->polyhedron.r_eq()) +
                       " with at most " + std::to_string(options.max_faces) + " faces");
  best_fid = measure_fidelity(mesh, best->polyhedron);  // both ways, for the chosen fit only
  for (const auto& w : best->warnings) warnings.push_back(w);
  const ConvexPolyhedron& poly = best->polyhedron;
  const double r_eq = poly.r_eq();
  if (hull.volume() > 0 && poly.volume() > 1.001 * hull.volume())
    warnings.push_back("the polyhedron is larger than the scan's convex hull (" + fmt(poly.volume() / hull.volume()) + "x)");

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
  for (const auto& p : best->planes) plane_rms.push_back(p.support ? nlohmann::json(nullptr) : nlohmann::json(p.rms / r_eq));
  rec["plane_rms_rel"] = plane_rms;
  rec["segmentation"] = {{"regions", best->regions},       {"merged", best->merged},
                         {"dropped_small", best->dropped_small}, {"dropped_for_max_faces", best->dropped_for_max},
                         {"support_planes", best->support_planes}, {"cell_m", best_seg.cell},
                         {"noise_rel", best_seg.noise / r_eq},   {"angle_deg", best_angle}};
  ConvertResult out;
  if (options.compare_hull) {
    const Fidelity hf = measure_fidelity(mesh, hull);
    rec["hull_rms_rel"] = hf.rms / r_eq;
    rec["hull_hausdorff_rel"] = hf.hausdorff / r_eq;
  }
  rec["warnings"] = warnings;
  rec["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.polyhedron = poly;
  out.scan = std::move(mesh);
  out.hull = std::move(hull);
  out.record = std::move(rec);
  return out;
}

}  // namespace ballast::scan
