// A Hummel series over packing seeds and the quasi-static check (hummel_series.h).
#include "ballast/sim/scenarios/hummel_series.h"

#include <algorithm>
#include <cmath>

#include "ballast/sim/analysis/curves.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

struct RunAtPeak {
  const HummelRun* run = nullptr;
  const HummelPeakResult* result = nullptr;
  Branch branch;
  double passing_gain = 0.0;  // mass passing 22 mm after minus before, percentage points
};

RunAtPeak run_at_peak(const HummelRun& run, size_t p, const CurveComparison& cmp) {
  if (p >= run.result.peaks.size()) throw InputError(run.label + ": fewer peak forces than the other runs");
  RunAtPeak r;
  r.run = &run;
  r.result = &run.result.peaks[p];
  try {
    r.branch = loading_branch(r.result->test.curve, cmp.seating_fraction * r.result->peak_target_N);
  } catch (const InputError& e) {
    throw InputError(run.label + ": " + e.what());
  }
  const Psd &b = r.result->psd_before, &a = r.result->psd_after;
  for (size_t i = 0; i < b.sieve_mm.size(); ++i)
    if (b.sieve_mm[i] == 22.0) r.passing_gain = a.passing_percent[i] - b.passing_percent[i];
  return r;
}

nlohmann::json row_of(const RunAtPeak& r) {
  const LoadTestResult& t = r.result->test;
  return {{"label", r.run->label},
          {"directory", r.run->dir},
          {"peak_force_N", t.peak_force_N},
          {"max_displacement_from_seating_m", t.max_plate_m - r.branch.seat_m},
          {"permanent_displacement_from_seating_m", t.final_plate_m - r.branch.seat_m},
          {"breaks", t.breaks.size()},
          {"loading_work_J", t.loading_work_J},
          {"passing_22mm_gain_percent_points", r.passing_gain}};
}

}  // namespace

nlohmann::json compare_hummel_series(const std::vector<HummelRun>& seeds, const HummelRun* speed_check,
                                     const HummelSettings& s, const CurveComparison& cmp) {
  if (seeds.size() < 2) throw InputError("a series needs at least two packing seeds");
  if (!(cmp.seating_fraction > 0.0 && cmp.seating_fraction < 1.0) || cmp.points < 2)
    throw InputError("curve comparison: expected a seating fraction in (0, 1) and at least 2 points");
  nlohmann::json per_peak = nlohmann::json::array();
  for (size_t p = 0; p < s.peak_forces_N.size(); ++p) {
    std::vector<RunAtPeak> runs;
    for (const auto& r : seeds) runs.push_back(run_at_peak(r, p, cmp));
    std::optional<RunAtPeak> check;
    const RunAtPeak* same = nullptr;  // the seed run the speed check reruns
    if (speed_check) {
      check = run_at_peak(*speed_check, p, cmp);
      for (const auto& r : runs)
        if (r.run->seed == speed_check->seed) same = &r;
      if (!same) throw InputError(speed_check->label + ": its seed is not in the series");
    }
    double range = 1e300;
    for (const auto& r : runs) range = std::min(range, r.branch.range_m);
    if (check) range = std::min(range, check->branch.range_m);
    std::vector<double> pair_rms;
    for (size_t a = 0; a < runs.size(); ++a)
      for (size_t b = a + 1; b < runs.size(); ++b) pair_rms.push_back(rms_difference(runs[a].branch, runs[b].branch, range, cmp.points));
    double pairs_sq = 0.0;
    for (double x : pair_rms) pairs_sq += x * x;
    const double seeds_rms = std::sqrt(pairs_sq / static_cast<double>(pair_rms.size()));

    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : runs) rows.push_back(row_of(r));
    auto stat = [&](const char* key) {
      std::vector<double> v;
      for (const auto& r : rows) v.push_back(r[key].get<double>());
      const MeanSd m = mean_sd(v);
      return nlohmann::json{{"mean", m.mean}, {"sd", m.sd}};
    };
    nlohmann::json j = {{"peak_force_target_N", s.peak_forces_N[p]},
                        {"seeds", seeds.size()},
                        {"compared_range_m", range},
                        {"rms_force_difference_between_seeds_N",
                         {{"rms_over_pairs", seeds_rms},
                          {"min", *std::min_element(pair_rms.begin(), pair_rms.end())},
                          {"max", *std::max_element(pair_rms.begin(), pair_rms.end())}}}};
    for (const char* k : {"peak_force_N", "max_displacement_from_seating_m", "permanent_displacement_from_seating_m", "breaks",
                          "loading_work_J", "passing_22mm_gain_percent_points"})
      j[k] = stat(k);
    if (check) {
      const double diff = rms_difference(check->branch, same->branch, range, cmp.points);
      const nlohmann::json c = row_of(*check), o = row_of(*same);
      j["speed_check"] = {{"label", speed_check->label},
                          {"plate_speed_m_s", speed_check->plate_speed_m_s},
                          {"compared_with", same->run->label},
                          {"rms_force_difference_N", diff},
                          {"quasi_static", diff < seeds_rms},
                          {"max_displacement_change_m", c["max_displacement_from_seating_m"].get<double>() -
                                                            o["max_displacement_from_seating_m"].get<double>()},
                          {"permanent_displacement_change_m", c["permanent_displacement_from_seating_m"].get<double>() -
                                                                  o["permanent_displacement_from_seating_m"].get<double>()},
                          {"breaks_change", c["breaks"].get<double>() - o["breaks"].get<double>()}};
      rows.push_back(c);
    }
    j["rows"] = rows;
    per_peak.push_back(j);
  }
  nlohmann::json runs_json = nlohmann::json::array();
  for (const auto& r : seeds)
    runs_json.push_back({{"label", r.label}, {"seed", r.seed}, {"directory", r.dir}, {"plate_speed_m_s", r.plate_speed_m_s}});
  if (speed_check)
    runs_json.push_back({{"label", speed_check->label}, {"seed", speed_check->seed}, {"directory", speed_check->dir},
                         {"plate_speed_m_s", speed_check->plate_speed_m_s}, {"speed_check", true}});
  return {{"comparison",
           {{"seating_fraction_of_peak", cmp.seating_fraction},
            {"points", cmp.points},
            {"displacement_origin", "the force first reaching the seating load on the loading branch"},
            {"quasi_static_when", "the speed check's RMS force difference to its seed's run is below the RMS over pairs of seeds"}}},
          {"runs", runs_json},
          {"peaks", per_peak}};
}

}  // namespace ballast::sim
