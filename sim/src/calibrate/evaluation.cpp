#include "ballast/sim/calibrate/evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "ballast/shape/generate/generator.h"
#include "ballast/sim/sim_error.h"

namespace fs = std::filesystem;

namespace ballast::sim {

std::string EvaluationTask::key() const {
  std::string k;
  char buf[24];
  for (double v : values) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    std::snprintf(buf, sizeof buf, "%016llx:", static_cast<unsigned long long>(bits));
    k += buf;
  }
  k += "s" + std::to_string(seed);
  if (keep_curves) k += "c";
  return k;
}

nlohmann::json to_json(const EvaluationTask& t) {
  nlohmann::json j = {{"values", t.values}, {"seed", t.seed}, {"keep_curves", t.keep_curves}};
  if (!t.model.empty()) j["model"] = t.model;
  return j;
}

EvaluationTask task_from_json(const nlohmann::json& j) {
  EvaluationTask t;
  t.values = j.at("values").get<std::vector<double>>();
  t.seed = j.at("seed").get<std::uint64_t>();
  t.keep_curves = j.at("keep_curves").get<bool>();
  t.model = j.value("model", std::string());
  return t;
}

nlohmann::json to_json(const EvaluationResult& r) {
  nlohmann::json j = {{"ok", r.ok}, {"error", r.error}, {"features", r.features}, {"steps", r.steps},
                      {"wall_s", r.wall_s}, {"breaks", r.breaks}};
  for (const auto& c : r.curves)
    j["curves"].push_back({{"peak_target_N", c.peak_target_N}, {"travel_m", c.travel_m}, {"force_N", c.force_N},
                           {"unloading", c.unloading}});
  return j;
}

EvaluationResult result_from_json(const nlohmann::json& j) {
  EvaluationResult r;
  r.ok = j.at("ok").get<bool>();
  r.error = j.at("error").get<std::string>();
  r.features = j.at("features").get<std::vector<double>>();
  r.steps = j.at("steps").get<std::int64_t>();
  r.wall_s = j.at("wall_s").get<double>();
  r.breaks = j.at("breaks").get<int>();
  if (j.contains("curves"))
    for (const auto& c : j["curves"])
      r.curves.push_back({c.at("peak_target_N").get<double>(), c.at("travel_m").get<std::vector<double>>(),
                          c.at("force_N").get<std::vector<double>>(), c.at("unloading").get<std::vector<bool>>()});
  return r;
}

io::ShapeSet pack_for_seed(const CalibrationProblem& p, std::uint64_t seed, const std::string& cache_dir) {
  const std::string file =
      cache_dir.empty() ? "" : cache_dir + "/deposit_" + std::to_string(seed) + "_" + p.pack_fingerprint() + ".shapes.json";
  if (!file.empty() && fs::exists(file)) return io::read_shape_set(file);
  HummelSettings s = p.settings;
  s.seed = seed;
  std::vector<ConvexPolyhedron> rocks;
  if (!p.shapes_file.empty()) {
    for (auto& e : io::read_shapes_any(p.shapes_file).shapes) rocks.push_back(std::move(e.shape));
  } else {
    generate::GeneratorSettings g;
    g.count = p.rock_count;
    g.seed = seed;
    for (auto& r : generate::generate_rocks(g)) rocks.push_back(std::move(r.shape));
  }
  HummelPack filled = deposit_hummel(rocks, s);
  if (!file.empty()) {
    fs::create_directories(cache_dir);
    // Atomic (a temporary named by the process, renamed): ranks sharing the folder may fill the same
    // seed at once and write the same bytes; within a process the caller fills each seed once.
    io::write_shape_set(filled.pack, file);
  }
  return std::move(filled.pack);
}

namespace {

SimulatedCurve thin(const LoadTestResult& t, double peak) {
  SimulatedCurve c;
  c.peak_target_N = peak;
  const size_t n = t.curve.size();
  const size_t every = std::max<size_t>(1, (n + 399) / 400);
  for (size_t i = 0; i < n; ++i)
    if (i % every == 0 || i + 1 == n) {
      c.travel_m.push_back(t.curve[i].crosshead_m);
      c.force_N.push_back(t.curve[i].force_N);
      c.unloading.push_back(t.curve[i].phase == Phase::unload);
    }
  return c;
}

}  // namespace

// Ends a loading once the sample has broken more than `cap` times (CalibrationProblem::max_breaks_per_rock).
class BreakCap final : public RunObserver {
 public:
  explicit BreakCap(long cap) : cap_(cap) {}
  bool stop(const CurveSample& s) override {
    if (cap_ > 0 && s.breaks > cap_) hit_ = std::max<long>(hit_, s.breaks);
    return hit_ > 0;
  }
  long hit() const { return hit_; }

 private:
  long cap_, hit_ = 0;
};

EvaluationResult evaluate(const CalibrationProblem& p, const io::ShapeSet& deposit, const EvaluationTask& task) {
  EvaluationResult r;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    HummelSettings s = p.settings_at(task.values);
    s.seed = task.seed;
    const io::ShapeSet pack = settle_hummel(deposit, s).pack;
    const long rocks = static_cast<long>(pack.shapes.size());
    BreakCap cap(p.max_breaks_per_rock > 0.0 ? std::max(1L, std::lround(p.max_breaks_per_rock * double(rocks))) : 0L);
    const HummelResult h = run_hummel_shared(pack, s, {&cap});
    if (h.stopped) {
      std::ostringstream m;
      m << "stopped after " << cap.hit() << " breaks, more than max_breaks_per_rock " << p.max_breaks_per_rock << " x "
        << rocks << " rocks: the sample pulverised, far from a Hummel test's breakage (the point is left out)";
      r.breaks = static_cast<int>(cap.hit());
      for (const auto& pk : h.peaks) r.steps = std::max(r.steps, pk.test.steps);  // the loading that stopped
      throw RunError(m.str());
    }
    const std::vector<double> peaks = s.peak_forces_N;
    for (const auto& rec : p.recordings) {
      size_t k = 0;
      while (k < peaks.size() && peaks[k] != rec.peak_force_N) ++k;
      const HummelPeakResult& pk = h.peaks.at(k);
      std::vector<double> passing;
      if (!rec.spec.sieves_mm.empty()) passing = passing_at(pk.psd_after, rec.spec.sieves_mm);
      const auto f = curve_features(curve_points(pk.test), rec.peak_force_N, rec.spec, passing);
      r.features.insert(r.features.end(), f.begin(), f.end());
    }
    for (size_t k = 0; k < h.peaks.size(); ++k) {
      r.steps += h.peaks[k].test.steps;
      if (task.keep_curves) r.curves.push_back(thin(h.peaks[k].test, peaks[k]));
    }
    r.breaks = h.peaks.empty() ? 0 : static_cast<int>(h.peaks.back().test.breaks.size());
    r.ok = true;
  } catch (const SimError& e) {
    r.ok = false;
    r.error = e.what();
    r.features.clear();
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace ballast::sim
