#include "ballast/campaign/runners.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <mpi.h>
#include <mutex>
#include <omp.h>
#include <thread>

#include "ballast/campaign/journal.h"
#include "ballast/sim/sim_error.h"

namespace ballast::campaign {
namespace {

// Tasks shared by threads (and, on rank 0, the MPI dispatcher): a queue of indices to run and a
// queue of finished ones for the calling thread to report.
struct Board {
  std::mutex m;
  std::condition_variable cv;
  std::deque<size_t> todo, finished;
  std::exception_ptr error;
};

void thread_worker(Board& b, const std::vector<sim::EvaluationTask>& tasks, std::vector<sim::EvaluationResult>& results,
                   const TaskFunction& run) {
  omp_set_num_threads(1);  // one run per thread: the run's own loops stay serial
  for (;;) {
    size_t i;
    {
      std::lock_guard<std::mutex> lock(b.m);
      if (b.todo.empty() || b.error) return;
      i = b.todo.front();
      b.todo.pop_front();
    }
    try {
      sim::EvaluationResult r = run(tasks[i]);
      std::lock_guard<std::mutex> lock(b.m);
      results[i] = std::move(r);
      b.finished.push_back(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(b.m);
      if (!b.error) b.error = std::current_exception();
    }
    b.cv.notify_all();
  }
}

constexpr int kTagTask = 1, kTagResult = 2, kTagStop = 3;

void send_text(const std::string& s, int to, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

std::string receive_text(const MPI_Status& st) {
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(static_cast<size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}

}  // namespace

sim::TaskRunner local_runner(int threads, TaskFunction run) {
  return [threads, run](const std::vector<sim::EvaluationTask>& tasks, std::vector<sim::EvaluationResult>& results,
                        const std::function<void(size_t)>& done) {
    results.resize(tasks.size());
    Board b;
    for (size_t i = 0; i < tasks.size(); ++i) b.todo.push_back(i);
    const int n = std::max(1, std::min<int>(threads, static_cast<int>(tasks.size())));
    std::vector<std::thread> pool;
    for (int t = 0; t < n; ++t) pool.emplace_back(thread_worker, std::ref(b), std::cref(tasks), std::ref(results), std::cref(run));
    size_t reported = 0;
    while (reported < tasks.size()) {
      std::unique_lock<std::mutex> lock(b.m);
      b.cv.wait(lock, [&] { return !b.finished.empty() || b.error; });
      if (b.error) break;
      while (!b.finished.empty()) {
        const size_t i = b.finished.front();
        b.finished.pop_front();
        lock.unlock();
        done(i);
        ++reported;
        lock.lock();
      }
    }
    for (auto& t : pool) t.join();
    if (b.error) std::rethrow_exception(b.error);
  };
}

sim::TaskRunner journaled(Journal& journal, sim::TaskRunner inner) {
  return [&journal, inner](const std::vector<sim::EvaluationTask>& tasks, std::vector<sim::EvaluationResult>& results,
                           const std::function<void(size_t)>& done) {
    results.resize(tasks.size());
    std::vector<sim::EvaluationTask> todo;
    std::vector<size_t> index;
    for (size_t i = 0; i < tasks.size(); ++i) {
      if (const sim::EvaluationResult* r = journal.find(tasks[i])) {
        results[i] = *r;
        done(i);
      } else {
        todo.push_back(tasks[i]);
        index.push_back(i);
      }
    }
    if (todo.empty()) return;
    std::vector<sim::EvaluationResult> fresh;
    inner(todo, fresh, [&](size_t k) {
      journal.append(todo[k], fresh[k]);
      results[index[k]] = fresh[k];
      done(index[k]);
    });
  };
}

bool MpiSession::launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

MpiSession::MpiSession(int* argc, char*** argv) {
  if (!launched()) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  initialised_ = true;
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    initialised_ = false;
    throw sim::RunError("MPI: the library does not allow threads beside MPI calls (MPI_THREAD_FUNNELED)");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (!initialised_) return;
  if (rank_ == 0) stop();
  MPI_Finalize();
}

void MpiSession::stop() {
  if (!initialised_ || rank_ != 0 || stopped_) return;
  for (int r = 1; r < size_; ++r) send_text("", r, kTagStop);
  stopped_ = true;
}

void MpiSession::serve(const TaskFunction& run) {
  omp_set_num_threads(1);
  for (;;) {
    MPI_Status st;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    const std::string msg = receive_text(st);
    if (st.MPI_TAG == kTagStop) return;
    const nlohmann::json j = nlohmann::json::parse(msg);
    sim::EvaluationResult r;
    try {
      r = run(sim::task_from_json(j.at("task")));
    } catch (const std::exception& e) {
      r.ok = false;
      r.error = std::string("rank ") + std::to_string(rank_) + ": " + e.what();
    }
    send_text(nlohmann::json{{"i", j.at("i")}, {"result", sim::to_json(r)}}.dump(), 0, kTagResult);
  }
}

sim::TaskRunner MpiSession::runner(int local_threads, TaskFunction run) {
  const int ranks = size_;
  return [ranks, local_threads, run](const std::vector<sim::EvaluationTask>& tasks, std::vector<sim::EvaluationResult>& results,
                                     const std::function<void(size_t)>& done) {
    results.resize(tasks.size());
    Board b;
    for (size_t i = 0; i < tasks.size(); ++i) b.todo.push_back(i);
    std::vector<std::thread> pool;
    for (int t = 0; t < local_threads; ++t)
      pool.emplace_back(thread_worker, std::ref(b), std::cref(tasks), std::ref(results), std::cref(run));
    std::vector<bool> busy(static_cast<size_t>(ranks), false);
    size_t reported = 0;
    while (reported < tasks.size()) {
      bool acted = false;
      // Hand a task to every idle rank.
      for (int r = 1; r < ranks; ++r) {
        if (busy[static_cast<size_t>(r)]) continue;
        size_t i;
        {
          std::lock_guard<std::mutex> lock(b.m);
          if (b.todo.empty()) break;
          i = b.todo.front();
          b.todo.pop_front();
        }
        send_text(nlohmann::json{{"i", i}, {"task", sim::to_json(tasks[i])}}.dump(), r, kTagTask);
        busy[static_cast<size_t>(r)] = true;
        acted = true;
      }
      // Collect what the ranks finished.
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &st);
      if (flag) {
        const nlohmann::json j = nlohmann::json::parse(receive_text(st));
        const size_t i = j.at("i").get<size_t>();
        results[i] = sim::result_from_json(j.at("result"));
        busy[static_cast<size_t>(st.MPI_SOURCE)] = false;
        done(i);
        ++reported;
        acted = true;
      }
      // And what this rank's threads finished.
      std::deque<size_t> mine;
      {
        std::lock_guard<std::mutex> lock(b.m);
        if (b.error) break;
        mine.swap(b.finished);
      }
      for (size_t i : mine) done(i), ++reported, acted = true;
      if (!acted) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    for (auto& t : pool) t.join();
    if (b.error) std::rethrow_exception(b.error);
  };
}

}  // namespace ballast::campaign
