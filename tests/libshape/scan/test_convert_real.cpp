// The real-stone bars of issue 3 on the scans in ../shared/scans/ (not part of the repository; the
// test is skipped where the folder is absent: test_resources.h): every file converts; with <= 40 faces
// the polyhedron's rms distance is no worse than that of the stone's own convex hull, and its volume
// lies between 0.95x the scan's and the hull's.
#include <catch2/catch.hpp>
#include <filesystem>

#include "convert_support.h"
#include "test_resources.h"

using namespace ballast;

TEST_CASE("convert: real stones in the shared scans folder", "[convert][real]") {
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
  for (const std::string& file : files) {
    scan::ConvertOptions opt;
    opt.compare_hull = true;
    const scan::ConvertResult r = scan::convert_scan(file, opt);  // must not throw
    const auto& rec = r.record;
    const double hull_volume = r.hull.volume();
    const double volume = r.polyhedron.volume();
    const bool has_scan_volume = !rec["volume_scan_m3"].is_null();
    const double scan_volume = has_scan_volume ? rec["volume_scan_m3"].get<double>() : 0.0;
    WARN(fs::path(file).filename().string()
         << ": " << rec["units"].get<std::string>() << (rec["units_inferred"].get<bool>() ? " (inferred)" : "") << ", "
         << r.polyhedron.num_faces() << " faces, rms " << rec["rms_rel"].get<double>() * 100 << " % (hull "
         << rec["hull_rms_rel"].get<double>() * 100 << " %), Hausdorff " << rec["hausdorff_rel"].get<double>() * 100
         << " % (hull " << rec["hull_hausdorff_rel"].get<double>() * 100 << " %), volume/scan "
         << (has_scan_volume ? volume / scan_volume : 0) << ", volume/hull " << volume / hull_volume << ", convexity "
         << (has_scan_volume ? scan_volume / hull_volume : 0) << ", " << rec["seconds"].get<double>() << " s");
    CHECK(r.polyhedron.num_faces() <= 40);
    CHECK(rec["rms_rel"].get<double>() <= rec["hull_rms_rel"].get<double>());
    CHECK(volume <= hull_volume * 1.0000001);
    if (has_scan_volume) CHECK(volume >= 0.95 * scan_volume);
    // Metres in the end whatever the file's unit: a ballast-sized rock.
    CHECK(r.polyhedron.r_eq() > 0.005);
    CHECK(r.polyhedron.r_eq() < 0.3);
  }
}
