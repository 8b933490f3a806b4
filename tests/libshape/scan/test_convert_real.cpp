// The real-stone bars (issues 3 and 18) on the scans in ../shared/scans/ (not part of the repository;
// the test is skipped where the folder is absent: test_resources.h), as meshes and as point clouds made
// from them (their vertices, as a photogrammetric cloud is, and 1000 points sampled over the surface
// with a scanner's noise): with the default options every file converts; with <= 40 faces the
// polyhedron's rms distance is no worse than that of the stone's own convex hull, and its volume lies
// between 0.95x the scan's (the mesh's, for its clouds) and the hull's; a clean cloud loses no point to
// the outlier removal.
#include <catch2/catch.hpp>
#include <filesystem>

#include "ballast/shape/scan/read_mesh.h"
#include "convert_support.h"
#include "test_resources.h"

using namespace ballast;

namespace {

void check_bars(const std::string& name, const scan::ConvertResult& r, const nlohmann::json& scan_volume) {
  const auto& rec = r.record;
  const double hull_volume = r.hull.volume();
  const double volume = r.polyhedron.volume();
  WARN(name << ": " << rec["units"].get<std::string>() << (rec["units_inferred"].get<bool>() ? " (inferred)" : "")
            << ", " << r.polyhedron.num_faces() << " faces, rms " << rec["rms_rel"].get<double>() * 100 << " % (hull "
            << rec["hull_rms_rel"].get<double>() * 100 << " %), Hausdorff " << rec["hausdorff_rel"].get<double>() * 100
            << " % (hull " << rec["hull_hausdorff_rel"].get<double>() * 100 << " %), volume/scan "
            << (scan_volume.is_null() ? 0 : volume / scan_volume.get<double>()) << ", volume/hull "
            << volume / hull_volume << ", " << rec["selection"]["candidates"] << " candidates, "
            << rec["seconds"].get<double>() << " s");
  INFO(name);
  CHECK(rec["selection"]["rule"] == "fidelity");
  CHECK(r.polyhedron.num_faces() <= 40);
  CHECK(rec["rms_rel"].get<double>() <= rec["hull_rms_rel"].get<double>());
  CHECK(volume <= hull_volume * 1.0000001);
  if (!scan_volume.is_null()) CHECK(volume >= 0.95 * scan_volume.get<double>());
  // Metres in the end whatever the file's unit: a ballast-sized rock.
  CHECK(r.polyhedron.r_eq() > 0.005);
  CHECK(r.polyhedron.r_eq() < 0.3);
  // The target is met, or a warning names it.
  bool warned = false;
  for (const auto& w : rec["warnings"])
    warned = warned || w.get<std::string>().find("misses the target") != std::string::npos;
  CHECK(rec["selection"]["target_met"].get<bool>() != warned);
}

}  // namespace

TEST_CASE("convert: real stones in the shared scans folder, meshes and clouds", "[convert][real]") {
  namespace fs = std::filesystem;
  const auto scans = test::shared_path("scans");
  if (!scans) return;
  const fs::path folder = *scans;
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(folder)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".ply" || ext == ".stl")) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  REQUIRE(!files.empty());
  test::TempDir dir;
  for (const std::string& file : files) {
    const std::string stem = fs::path(file).stem().string();
    const scan::ConvertResult r = scan::convert_scan(file, {});  // must not throw
    const nlohmann::json scan_volume = r.record["volume_scan_m3"];
    check_bars(stem, r, scan_volume);
    // The clouds, in the file's unit.
    scan::ReadResult read = scan::read_scan_file(file);
    if (!read.welded) scan::weld_by_position(read.mesh);
    scan::repair_and_orient(read.mesh);
    Rng rng(7);
    scan::TriangleMesh sampled = scan::sample_point_cloud(read.mesh, 1000, rng, 5e-4 * read.mesh.bounds().diagonal());
    scan::TriangleMesh vertices = read.mesh;
    vertices.triangles.clear();
    for (const auto& [kind, cloud] : {std::pair{"sampled", &sampled}, std::pair{"vertices", &vertices}}) {
      const std::string path = dir.file(stem + "_" + kind + ".xyz");
      scan::write_xyz(*cloud, path);
      const scan::ConvertResult c = scan::convert_scan(path, {});
      check_bars(stem + " (" + kind + ", " + std::to_string(cloud->vertices.size()) + " points)", c, scan_volume);
      INFO(stem << " " << kind);
      CHECK(c.record["outliers_removed"].get<int>() == 0);
    }
  }
}
