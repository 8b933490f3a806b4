#include "ballast/campaign/journal.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include "ballast/sim/sim_error.h"

namespace ballast::campaign {

Journal::Journal(const std::string& path, const std::string& fingerprint, bool resume) : path_(path) {
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && !resume)
    throw sim::InputError(path + ": a journal of an earlier campaign is there: give --resume to continue it, or another --out");
  if (!exists && resume) throw sim::InputError(path + ": no journal to resume (expected the --out folder of an interrupted campaign)");
  if (exists) {
    if (!S_ISREG(st.st_mode)) throw sim::InputError(path + ": not a regular file");
    std::ifstream in(path, std::ios::binary);
    std::string line;
    std::streamoff good_end = 0, pos = 0;
    size_t lineno = 0;
    while (std::getline(in, line)) {
      const bool complete = !in.eof();  // a last line without its newline is torn
      pos += static_cast<std::streamoff>(line.size()) + (complete ? 1 : 0);
      ++lineno;
      if (!complete) {
        ++torn_;
        break;
      }
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(line);
      } catch (const std::exception&) {
        throw sim::InputError(path + ":" + std::to_string(lineno) + ": not a journal line (expected one JSON object per line)");
      }
      if (lineno == 1) {
        if (!j.contains("fingerprint") || j["fingerprint"] != fingerprint)
          throw sim::InputError(path + ":1: this journal is of another campaign (fingerprint " +
                                (j.contains("fingerprint") ? j["fingerprint"].dump() : std::string("none")) + ", this one " +
                                fingerprint + "): the config, recordings' peaks, seeds or rocks differ");
      } else {
        try {
          cache_[j.at("key").get<std::string>()] = sim::result_from_json(j.at("result"));
        } catch (const std::exception& e) {
          throw sim::InputError(path + ":" + std::to_string(lineno) + ": a journal line without its task or result");
        }
      }
      good_end = pos;
    }
    in.close();
    if (lineno == 0) throw sim::InputError(path + ": an empty journal");
    // Drop a torn last line so that the next append starts a line of its own.
    if (torn_ && ::truncate(path.c_str(), good_end) != 0)
      throw sim::InputError(path + ": cannot drop its torn last line: " + std::strerror(errno));
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw sim::InputError(path + ": cannot open the journal: " + std::strerror(errno));
  if (!exists) {
    const std::string head = nlohmann::json{{"fingerprint", fingerprint}, {"journal", "ballast calibrate"}}.dump() + "\n";
    if (::write(fd_, head.data(), head.size()) != static_cast<ssize_t>(head.size()) || ::fdatasync(fd_) != 0)
      throw sim::RunError(path + ": cannot write the journal: " + std::strerror(errno));
  }
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

const sim::EvaluationResult* Journal::find(const sim::EvaluationTask& t) const {
  const auto it = cache_.find(t.key());
  if (it == cache_.end()) return nullptr;
  ++replayed_;
  return &it->second;
}

void Journal::append(const sim::EvaluationTask& t, const sim::EvaluationResult& r) {
  const std::string line = nlohmann::json{{"key", t.key()}, {"task", sim::to_json(t)}, {"result", sim::to_json(r)}}.dump() + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  // One write of the whole line: with O_APPEND a reader (or a crash) sees it whole or torn at the end.
  if (::write(fd_, line.data(), line.size()) != static_cast<ssize_t>(line.size()) || ::fdatasync(fd_) != 0)
    throw sim::RunError(path_ + ": cannot append to the journal: " + std::strerror(errno));
  cache_[t.key()] = r;
}

}  // namespace ballast::campaign
