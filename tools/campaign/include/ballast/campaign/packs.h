// Each packing seed's pack for a campaign's runs: filled (or read from the cache folder) once per
// process, by whichever thread asks first; the others wait for it.
#pragma once
#include <future>
#include <map>
#include <mutex>
#include <string>

#include "ballast/campaign/runners.h"
#include "ballast/sim/calibrate/evaluation.h"

namespace ballast::campaign {

class PackStore {
 public:
  PackStore(const sim::CalibrationProblem& p, std::string cache_dir) : p_(p), dir_(std::move(cache_dir)) {}
  const io::ShapeSet& get(std::uint64_t seed);

 private:
  const sim::CalibrationProblem& p_;
  std::string dir_;
  std::mutex m_;
  std::map<std::uint64_t, std::shared_future<io::ShapeSet>> packs_;
};

// A task: its seed's pack from `packs`, then sim::evaluate.
TaskFunction evaluation_task(const sim::CalibrationProblem& p, PackStore& packs);

}  // namespace ballast::campaign
