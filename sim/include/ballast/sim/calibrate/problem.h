// What a calibration is asked to do (docs/calibrate.md): the scenario with its fixed settings, the
// recordings with what the lab knows of each, the free parameters with bounds and scale, what the
// objective compares, and the campaign's budget. Read from calib.toml:
//
//   [calibration]   scenario = "hummel", seeds, scatter_seeds, design points per stage, threads
//   [scenario]      any key of the scenario's config table ([hummel], docs/config.md)
//   [[recording]]   file, peak_force_N (default: the recorded peak), psd (a sieve analysis file)
//   [[parameter]]   key, min, max, scale = "linear" | "log"
//   [objective]     seating_fraction, load_levels, unload_levels, weights per phase, noise floors
#pragma once
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/sim/calibrate/features.h"
#include "ballast/sim/calibrate/recording.h"
#include "ballast/sim/scenarios/hummel.h"

namespace ballast::sim {

struct FreeParameter {
  std::string key;  // a numeric key of the scenario's config table
  double min = 0.0, max = 0.0;
  bool log_scale = false;
  // The parameter from the unit interval and back (linear in the value, or in its logarithm).
  double value(double u) const;
  double unit(double value) const;
};

struct RecordingInput {
  Recording recording;
  double peak_force_N = 0.0;  // the peak the simulation loads to (the lab's target; default the recorded peak)
  FeatureSpec spec;           // the objective's spec, with this recording's sieves when it has a PSD
  std::vector<double> features;       // the recording's feature values (m; PSD %)
  std::vector<double> sensor_cov;     // their covariance from the sensor noise, row-major n x n
};

struct CalibrationProblem {
  std::string config_path;
  std::string scenario = "hummel";
  HummelSettings settings;  // the fixed settings; the free parameters are set on a copy per run
  std::vector<std::uint64_t> seeds = {1, 2};       // packing seeds of every evaluation (common random numbers)
  // Extra packs run once, to measure the scatter: 16 packs in all determine the correlations of a
  // curve's travels (docs/calibrate.md, "C").
  std::vector<std::uint64_t> scatter_seeds = {3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
  long rock_count = 150;                // rocks generated per seed (22/32 mm equant, the generator's defaults)
  std::string shapes_file;              // or these rocks (a .shapes.json), cycled to fill
  std::string pack_cache;               // where packs are kept (empty: DIR/packs); campaigns may share it
  int design_points = 0;                // stage 1 (Latin hypercube over the whole box); 0: 4p + 4
  int zoom_points = 0;                  // stage 2 (Latin hypercube over the posterior's box); 0: 3p + 3
  int posterior_points = 0;             // stage 3 (drawn from the posterior); 0: 2p + 2
  // Points run first, before the design, in the parameters' own units: a warm start (a diagnosis's
  // refit starts at the baseline's best fit with the mechanism off). They enter the response surface.
  std::vector<std::vector<double>> start_points;
  int threads = 0;                      // local worker threads (0: the machine's cores)
  // A run stops, and its point is left out of the response surface, once its sample has broken more
  // than this many times per rock it started with (0: never): a pulverised sample is far from any
  // Hummel recording, and its thousands of fragments make it the campaign's slowest run by far.
  double max_breaks_per_rock = 3.0;
  std::vector<FreeParameter> parameters;
  FeatureSpec spec;
  std::vector<RecordingInput> recordings;
  std::map<std::string, double> phase_weights;  // phase -> weight (absent: 1)
  double psd_noise_percent = 1.0;       // a sieve analysis' own error, % passing
  nlohmann::json config_echo;           // every setting as read (calibration.json)
  // What reading the inputs found worth telling the user (every campaign on the problem repeats them).
  std::vector<std::string> notices;

  // The peaks every run loads to (the recordings', distinct, ascending).
  std::vector<double> peaks_N() const;
  // The settings of one run: the fixed ones with the free parameters at `values`.
  HummelSettings settings_at(const std::vector<double>& values) const;
  // Feature names and phases, all recordings in order ("r1.load_0.5").
  std::vector<Feature> features() const;
  std::vector<std::string> feature_names() const;
  std::size_t feature_count() const;
  // What identifies the campaign's results: the scenario settings, parameters, seeds, rocks. A journal
  // written for another fingerprint is refused on --resume.
  std::string fingerprint() const;
  // What identifies a pack: the scenario's fixed settings and the rocks (not the free parameters, not
  // the peaks), so that campaigns on the same device and rocks share their packs.
  std::string pack_fingerprint() const;
};

// Reads calib.toml and the recordings (InputError "file:line: ..." for any bad input).
CalibrationProblem read_calibration(const std::string& config_path, const std::vector<std::string>& recording_paths);
// The problem's recordings' features and sensor covariance (called by read_calibration; exposed for
// a caller that builds a problem in code).
void prepare_recording(RecordingInput& r, const FeatureSpec& spec, double psd_noise_percent);

}  // namespace ballast::sim
