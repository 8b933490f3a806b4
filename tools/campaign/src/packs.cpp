#include "ballast/campaign/packs.h"

namespace ballast::campaign {

const io::ShapeSet& PackStore::get(std::uint64_t seed) {
  std::unique_lock<std::mutex> lock(m_);
  if (auto it = packs_.find(seed); it != packs_.end()) {
    std::shared_future<io::ShapeSet> f = it->second;
    lock.unlock();
    return f.get();  // the shared state lives on in the map
  }
  std::promise<io::ShapeSet> pr;
  std::shared_future<io::ShapeSet> f = pr.get_future().share();
  packs_.emplace(seed, f);
  lock.unlock();
  try {
    pr.set_value(sim::pack_for_seed(p_, seed, dir_));
  } catch (...) {
    pr.set_exception(std::current_exception());
  }
  return f.get();
}

TaskFunction evaluation_task(const sim::CalibrationProblem& p, PackStore& packs) {
  return [&p, &packs](const sim::EvaluationTask& t) { return sim::evaluate(p, packs.get(t.seed), t); };
}

}  // namespace ballast::campaign
