#include "ballast/shape/io/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "ballast/shape/io/number_text.h"

namespace ballast::io {

namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// "2 GiB" for round sizes, else the byte count: the limit is usually a power of two.
std::string size_text(std::uint64_t bytes) {
  for (const auto& [unit, shift] : {std::pair{"GiB", 30}, {"MiB", 20}, {"KiB", 10}})
    if (bytes >= (std::uint64_t{1} << shift) && bytes % (std::uint64_t{1} << shift) == 0)
      return std::to_string(bytes >> shift) + " " + unit;
  return std::to_string(bytes) + " bytes";
}

[[noreturn]] void too_large(const std::string& path, std::uint64_t size, std::uint64_t limit) {
  throw IoError(path + ": " + std::to_string(size) + " bytes, more than the " + size_text(limit) +
                " limit on input files (set " + kMaxInputBytesVariable + " to read larger files)");
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

std::uint64_t max_input_bytes() {
  const char* text = std::getenv(kMaxInputBytesVariable);
  if (!text || !*text) return kDefaultMaxInputBytes;
  const std::string_view s(text);
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  std::string_view suffix(end, s.data() + s.size() - end);
  int shift = -1;
  if (suffix.empty())
    shift = 0;
  else if (suffix == "K" || suffix == "k")
    shift = 10;
  else if (suffix == "M" || suffix == "m")
    shift = 20;
  else if (suffix == "G" || suffix == "g")
    shift = 30;
  if (ec != std::errc() || end == s.data() || shift < 0 || value == 0 || value > (UINT64_MAX >> shift))
    throw IoError(std::string(kMaxInputBytesVariable) + "='" + text +
                  "': expected a positive byte count, optionally with a suffix K, M or G (e.g. 512M)");
  return value << shift;
}

std::uint64_t check_input_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw IoError("cannot open " + path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw IoError(path + ": " + kind_of(st.st_mode) + ", expected a regular file to read");
  const std::uint64_t size = static_cast<std::uint64_t>(st.st_size);
  const std::uint64_t limit = max_input_bytes();
  if (size > limit) too_large(path, size, limit);
  return size;
}

std::string read_input_file(const std::string& path) {
  check_input_file(path);
  const std::uint64_t limit = max_input_bytes();
  // O_NONBLOCK: if the path was swapped for a FIFO since the check, open must not wait for a writer.
  Fd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (fd.get() < 0) throw IoError("cannot open " + path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw IoError("cannot read " + path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw IoError(path + ": " + kind_of(st.st_mode) + ", expected a regular file to read");
  const int flags = ::fcntl(fd.get(), F_GETFL);
  if (flags >= 0) ::fcntl(fd.get(), F_SETFL, flags & ~O_NONBLOCK);
  std::string bytes;
  bytes.reserve(static_cast<size_t>(std::min<std::uint64_t>(static_cast<std::uint64_t>(st.st_size), limit)));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError("cannot read " + path + ": " + std::strerror(errno));
    }
    if (n == 0) break;
    if (bytes.size() + static_cast<size_t>(n) > limit) too_large(path, bytes.size() + static_cast<size_t>(n), limit);
    bytes.append(buffer, static_cast<size_t>(n));
  }
  return bytes;
}

void check_claimed_count(std::string_view where, std::uint64_t count, std::string_view what,
                         std::uint64_t min_bytes_each, std::uint64_t bytes_available) {
  const std::string claim =
      std::string(where) + ": the header announces " + std::to_string(count) + " " + std::string(what);
  if (count > kMaxElements)
    throw IoError(claim + ", more than the " + std::to_string(kMaxElements) + " a file may hold (a corrupt count?)");
  // count <= 1e8 and min_bytes_each is small: no overflow.
  if (count * min_bytes_each > bytes_available)
    throw IoError(claim + ", which need at least " + std::to_string(count * min_bytes_each) + " bytes, but only " +
                  std::to_string(bytes_available) + " follow (a truncated file or a corrupt count)");
}

std::string coordinate_problem(double x, double y, double z) {
  const double c[3] = {x, y, z};
  for (int k = 0; k < 3; ++k) {
    const std::string name = std::string("the ") + "xyz"[k] + " coordinate ";
    if (!std::isfinite(c[k])) return name + "is non-finite (" + exact_decimal(c[k]) + "), expected a finite number";
    if (std::abs(c[k]) > kMaxCoordinate)
      return name + exact_decimal(c[k]) + " is beyond +-" + exact_decimal(kMaxCoordinate) +
             " (out of range: volumes would overflow; a corrupt file or wrong units?)";
  }
  return "";
}

}  // namespace ballast::io
