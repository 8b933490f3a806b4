// Scan conversion speed (issue 3 bars: a 1M-triangle scan in <= 3 s and a 20k-triangle scan in
// <= 0.1 s on one core; issue 18: <= 0.2 s per real stone of up to 30k triangles), whole pipeline from
// the file with the default options: read, weld, repair, hull, segment, candidate fits, fidelity. The
// synthetic scans are made at run time with the synthetic-scan generator (18 faces, noise 0.5 % r_eq)
// into the temporary folder; the real stones are those in ../shared/scans (skipped where absent), as
// meshes and as 1000-point clouds sampled from them. Also the stages alone on the 1M scan.
// Run: build/bin/bench_convert --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "ballast/shape/scan/convert_scan.h"
#include "ballast/shape/scan/fidelity.h"
#include "ballast/shape/scan/fit_polyhedron.h"
#include "ballast/shape/scan/read_mesh.h"
#include "ballast/shape/scan/repair_mesh.h"
#include "ballast/shape/scan/segment_planes.h"
#include "ballast/shape/scan/synthetic_scan.h"

using namespace ballast;

namespace {

// The scan file of about `triangles` triangles, made once per process.
const std::string& scan_file(int triangles) {
  static std::map<int, std::string> files;
  auto it = files.find(triangles);
  if (it != files.end()) return it->second;
  Rng rng(42 + triangles);
  scan::SyntheticScanSpec spec;
  spec.faces = 18;
  spec.triangles = triangles;
  spec.noise_rel = 0.005;
  const auto s = scan::make_synthetic_scan(rng, spec);
  const std::string path =
      (std::filesystem::temp_directory_path() /
       ("ballast_bench_convert_" + std::to_string(::getpid()) + "_" + std::to_string(triangles) + ".stl"))
          .string();
  scan::write_binary_stl(s.mesh, path);
  return files[triangles] = path;
}

struct Cleanup {
  ~Cleanup() {
    std::error_code ignored;
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path(), ignored))
      if (e.path().filename().string().rfind("ballast_bench_convert_" + std::to_string(::getpid()) + "_", 0) == 0)
        std::filesystem::remove(e.path(), ignored);
  }
} cleanup;

void BM_ConvertScan(benchmark::State& state) {
  const std::string& path = scan_file(static_cast<int>(state.range(0)));
  scan::ConvertOptions opt;
  opt.units = "m";
  int faces = 0;
  for (auto _ : state) {
    auto r = scan::convert_scan(path, opt);
    faces = r.polyhedron.num_faces();
    benchmark::DoNotOptimize(faces);
  }
  state.counters["faces"] = faces;
}
BENCHMARK(BM_ConvertScan)->Arg(20000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

// The real stones of ../shared/scans, sorted by path: meshes, then 1000-point clouds sampled from them
// (seed 1, noise 0.05 % of the diagonal: a scanner's), then the meshes' own vertices as clouds (as a
// photogrammetric cloud is: 160-13 500 points), written as .xyz beside the synthetic scans.
const std::vector<std::string>& real_stones() {
  static std::vector<std::string> files = [] {
    std::vector<std::string> meshes, clouds, vertex_clouds;
    const std::filesystem::path folder = std::filesystem::path(BALLAST_SOURCE_DIR) / ".." / "shared" / "scans";
    std::error_code ignored;
    for (const auto& e : std::filesystem::recursive_directory_iterator(folder, ignored)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".ply" || ext == ".stl")) meshes.push_back(e.path().string());
    }
    std::sort(meshes.begin(), meshes.end());
    for (const std::string& m : meshes) {
      scan::ReadResult read = scan::read_scan_file(m);
      if (!read.welded) scan::weld_by_position(read.mesh);
      scan::repair_and_orient(read.mesh);
      Rng rng(1);
      const std::string path =
          (std::filesystem::temp_directory_path() / ("ballast_bench_convert_" + std::to_string(::getpid()) + "_" +
                                                     std::filesystem::path(m).stem().string() + "_cloud.xyz"))
              .string();
      scan::write_xyz(scan::sample_point_cloud(read.mesh, 1000, rng, 5e-4 * read.mesh.bounds().diagonal()), path);
      clouds.push_back(path);
      scan::TriangleMesh vertices = read.mesh;
      vertices.triangles.clear();
      vertex_clouds.push_back(path.substr(0, path.size() - 10) + "_vertices.xyz");
      scan::write_xyz(vertices, vertex_clouds.back());
    }
    meshes.insert(meshes.end(), clouds.begin(), clouds.end());
    meshes.insert(meshes.end(), vertex_clouds.begin(), vertex_clouds.end());
    return meshes;
  }();
  return files;
}

void BM_ConvertRealStone(benchmark::State& state) {
  const auto& files = real_stones();
  if (state.range(0) >= static_cast<int64_t>(files.size())) {
    state.SkipWithError("no such stone in ../shared/scans");
    return;
  }
  const std::string& path = files[state.range(0)];
  state.SetLabel(std::filesystem::path(path).filename().string());
  nlohmann::json record;
  try {
    for (auto _ : state) {
      auto r = scan::convert_scan(path, {});
      benchmark::DoNotOptimize(r.polyhedron.num_faces());
      record = std::move(r.record);
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  state.counters["faces"] = record["faces"].get<int>();
  state.counters["rms_rel"] = record["rms_rel"].get<double>();
  state.counters["hull_rms_rel"] = record["hull_rms_rel"].get<double>();
  state.counters["candidates"] = record["selection"]["candidates"].get<int>();
  state.counters["input_size"] =
      record["triangles"].is_null() ? record["points"].get<double>() : record["triangles"].get<double>();
}
BENCHMARK(BM_ConvertRealStone)->DenseRange(0, 23)->Unit(benchmark::kMillisecond)->UseRealTime();

// The stages, on the 1M scan, to see where the time goes.
void BM_Stages1M(benchmark::State& state) {
  const std::string& path = scan_file(1000000);
  const int stage = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    scan::ReadResult read;
    if (stage > 0) read = scan::read_scan_file(path);
    state.ResumeTiming();
    if (stage == 0) {
      read = scan::read_scan_file(path);
      benchmark::DoNotOptimize(read.mesh.vertices.data());
      continue;
    }
    scan::weld_by_position(read.mesh);
    auto report = scan::repair_and_orient(read.mesh);
    if (stage == 1) continue;
    const auto hull = ConvexPolyhedron::from_points(read.mesh.vertices);
    if (stage == 2) continue;
    scan::SegmentParams sp;
    sp.r_eq = hull.r_eq();
    const auto seg = scan::segment_planes(read.mesh, sp);
    const auto fit = scan::fit_polyhedron(read.mesh, seg, {});
    if (stage == 3) continue;
    benchmark::DoNotOptimize(scan::measure_fidelity(read.mesh, fit.polyhedron));
    (void)report;
  }
}
// 0 read, 1 read excluded + weld/repair, 2 + hull, 3 + segment/fit, 4 + fidelity
BENCHMARK(BM_Stages1M)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
