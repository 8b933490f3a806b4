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

// The figures of one loading, as summary.json's "result".
nlohmann::json hummel_peak_json(const sim::HummelPeakResult& r);

// Writes every file of a run (per peak and over them); returns the run's summary (DIR/summary.json).
nlohmann::json write_hummel_outputs(const std::string& dir, const sim::HummelSettings& s, const nlohmann::json& filling,
                                    const sim::HummelResult& result, const HummelRecorder* recorder);

}  // namespace ballast::output
