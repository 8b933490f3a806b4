// What `ballast hummel` writes, from the results in memory (sim/scenarios/hummel.h):
//   DIR/pack.shapes.json, DIR/pack.txt (Yade textPolyhedra)   the filled pack
//   DIR/peak_<F>kN/{force_displacement.csv, psd.csv, events.csv, summary.json, vtk/}
//   DIR/report.html, DIR/summary.json                          over all peak forces
#pragma once
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/output/vtk_frames.h"
#include "ballast/sim/scenarios/hummel.h"

namespace ballast::output {

// "peak_30kN" for 30000 N.
std::string peak_dir_name(double peak_N);
std::string kn_label(double force_N);

void write_hummel_pack(const std::string& dir, const io::ShapeSet& pack);

// Watches run_hummel for what the files need beyond the result: side views of the sample before the
// first loading and at each peak, and (when vtk) VTK frames per peak in DIR/peak_<F>kN/vtk.
class HummelRecorder final : public sim::RunObserver {
 public:
  HummelRecorder(std::string dir, std::vector<double> peaks_N, bool vtk);
  void stage(const sim::Simulation& sim, const std::string& name) override;
  void moment(const sim::Simulation& sim, const std::string& what) override;
  std::string before_svg;             // the sample before the first loading
  std::vector<std::string> peak_svg;  // per peak: the sample when the plate reverses

 private:
  std::string dir_;
  std::vector<double> peaks_;
  int loading_ = -1;
  std::unique_ptr<VtkFrames> vtk_;
};

// The names in summary.json that other commands read (report-index): written and read through these,
// so the writer and its readers cannot drift apart. DIR/summary.json holds "series" (one record per
// peak); DIR/peak_<F>kN/summary.json holds one record as "result".
namespace hummel_keys {
inline constexpr const char* series = "series";
inline constexpr const char* result = "result";
inline constexpr const char* filling = "filling";
inline constexpr const char* peak_target_N = "peak_force_target_N";
inline constexpr const char* peak_N = "peak_force_N";
inline constexpr const char* max_displacement_m = "max_displacement_m";
inline constexpr const char* permanent_displacement_m = "permanent_displacement_m";
inline constexpr const char* breaks = "breaks";
inline constexpr const char* rocks_before = "rocks_before";
inline constexpr const char* rocks_after = "rocks_after";
inline constexpr const char* wall_s = "wall_s";
}  // namespace hummel_keys

// The figures of one loading, as summary.json's "result".
nlohmann::json hummel_peak_json(const sim::HummelPeakResult& r);

// Writes every file of a run (per peak and over them); returns the run's summary (DIR/summary.json).
nlohmann::json write_hummel_outputs(const std::string& dir, const sim::HummelSettings& s, const nlohmann::json& filling,
                                    const sim::HummelResult& result, const HummelRecorder* recorder);

}  // namespace ballast::output
