// One run of a calibration: the scenario with the free parameters at given values on one packing
// seed's pack, reduced to the features the objective compares. Runs are independent and
// deterministic (the same task gives the same numbers, bit for bit, on any rank or thread), so a
// campaign can spread them anywhere and replay them from its journal.
#pragma once
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/calibrate/problem.h"

namespace ballast::sim {

struct EvaluationTask {
  std::vector<double> values;  // the free parameters, in the problem's order (their own units)
  std::uint64_t seed = 0;      // the packing seed
  bool keep_curves = false;    // also return the curves (the best fit's runs, for the report)
  // Which problem the task belongs to, for a runner that serves several (a diagnosis's stages over
  // MPI: a candidate's name; empty: the base problem). Not part of the key: each journal holds one.
  std::string model;
  // What identifies the task in a journal: the values' and seed's exact bits.
  std::string key() const;
};

struct SimulatedCurve {
  double peak_target_N = 0.0;
  std::vector<double> travel_m, force_N;  // crosshead travel, force; thinned to at most 400 points
  std::vector<bool> unloading;
};

struct EvaluationResult {
  bool ok = false;
  std::string error;             // why not (a peak out of reach, a failed run)
  std::vector<double> features;  // every recording's features in order (problem.features())
  std::vector<SimulatedCurve> curves;  // when asked: one per peak
  std::int64_t steps = 0;
  double wall_s = 0.0;
  int breaks = 0;                // at the highest peak
};

nlohmann::json to_json(const EvaluationTask& t);
EvaluationTask task_from_json(const nlohmann::json& j);
nlohmann::json to_json(const EvaluationResult& r);
EvaluationResult result_from_json(const nlohmann::json& j);

// The deposit of one seed: the tube filled and trimmed with the problem's fixed settings
// (deposit_hummel; the deposit materials, whatever the free parameters), so that every evaluation
// starts from the same deposits (common random numbers) and settles its own with its own materials,
// as the recording's sample was settled with the lab's. `cache_dir` (may be empty) keeps each as
// deposit_<seed>_<fingerprint>.shapes.json: read when present, written atomically after a fill (ranks
// that share the folder share them; a rank without it fills the same deposit itself).
io::ShapeSet pack_for_seed(const CalibrationProblem& p, std::uint64_t seed, const std::string& cache_dir);

// Runs the task: settles the seed's deposit with the task's materials (settle_hummel: the pack a
// Hummel test of those settings loads, bit for bit), loads it once to the highest peak, branches the
// unloading from each lower peak (run_hummel_shared), and measures each recording's features on the
// curve of its peak. A run that cannot reach a peak, or fails, returns ok = false with the reason
// (never throws for those). `steps` counts the loading's steps, not the settling's.
EvaluationResult evaluate(const CalibrationProblem& p, const io::ShapeSet& deposit, const EvaluationTask& task);

}  // namespace ballast::sim
