// The campaign's journal, DIR/journal.jsonl: one line per finished run (its task and result, numbers
// in 17 significant digits so that they read back to the same bits), appended with a single write()
// on a file opened with O_APPEND and flushed to disk (fdatasync) before the next. A crash (kill -9)
// can leave at most a torn last line, which reading ignores; the first line names the campaign's
// fingerprint, and a journal of another campaign is refused. On --resume the campaign starts again
// from the beginning and takes every result the journal holds instead of running it, so it reaches
// exactly the state of the interrupted campaign and goes on from there.
#pragma once
#include <map>
#include <mutex>
#include <string>

#include "ballast/sim/calibrate/evaluation.h"

namespace ballast::campaign {

class Journal {
 public:
  // Opens (creating when `resume` is false; a fresh campaign refuses an existing journal) DIR/journal.jsonl.
  Journal(const std::string& path, const std::string& fingerprint, bool resume);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  const sim::EvaluationResult* find(const sim::EvaluationTask& t) const;
  void append(const sim::EvaluationTask& t, const sim::EvaluationResult& r);
  size_t replayed() const { return replayed_; }
  size_t size() const { return cache_.size(); }
  size_t torn_lines() const { return torn_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::map<std::string, sim::EvaluationResult> cache_;
  mutable size_t replayed_ = 0;
  size_t torn_ = 0;
  std::mutex mutex_;
};

}  // namespace ballast::campaign
