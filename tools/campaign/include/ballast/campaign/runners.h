// Where a calibration's runs go. Every runner gives the same results for the same tasks (a run is
// deterministic), so a campaign is the same on one thread, many threads or many MPI ranks.
//
//   local_runner   a pool of threads on this machine, one run per thread (each run's own OpenMP
//                  team is 1 thread: many small independent runs use the cores better than one
//                  parallel run, whose loops are serial below their size thresholds anyway)
//   MpiSession     under `mpirun -np N`: rank 0 runs the campaign and hands tasks to the other ranks
//                  (dynamic: the next task to whichever rank is free) while its own threads run tasks
//                  too; the other ranks serve tasks until rank 0 says stop
//   journaled      wraps a runner: results already in the journal are returned without running, and
//                  every new result is appended to it as it arrives (journal.h)
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "ballast/sim/calibrate/campaign.h"

namespace ballast::campaign {

// Runs one task (e.g. find its seed's pack, then sim::evaluate).
using TaskFunction = std::function<sim::EvaluationResult(const sim::EvaluationTask&)>;

sim::TaskRunner local_runner(int threads, TaskFunction run);

class Journal;
sim::TaskRunner journaled(Journal& journal, sim::TaskRunner inner);

// MPI, when the program was started by mpirun (or another MPI launcher); otherwise inactive and free.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  bool active() const { return size_ > 1; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  // Rank 0: a runner that spreads tasks over the other ranks and `local_threads` threads of its own.
  sim::TaskRunner runner(int local_threads, TaskFunction run);
  // Other ranks: serve tasks until rank 0 stops the session (its destructor or stop()).
  void serve(const TaskFunction& run);
  // Rank 0: tell every other rank to return from serve().
  void stop();
  // True when this process was started by an MPI launcher (checked before MPI_Init).
  static bool launched();

 private:
  int rank_ = 0, size_ = 1;
  bool initialised_ = false, stopped_ = false;
};

}  // namespace ballast::campaign
