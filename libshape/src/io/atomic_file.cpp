#include "ballast/shape/io/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "ballast/shape/io/input_file.h"

namespace ballast::io {

namespace fs = std::filesystem;

namespace {
// iostreams do not report why they failed; errno usually says, if it was cleared beforehand.
std::string last_error() { return errno != 0 ? std::strerror(errno) : "write error"; }
}  // namespace

// No fsync before the rename: the rename already guarantees that readers see the old file or the
// new one, never a mix; surviving a power cut is not worth a disk flush per file for outputs (VTK
// frames, shape sets) that are all regenerable.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& writer) {
  const std::string temp = path + ".tmp-" + std::to_string(::getpid());
  auto discard_temp = [&] {
    std::error_code ignored;
    fs::remove(temp, ignored);
  };
  try {
    errno = 0;
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot write " + path + ": " + last_error());
    writer(out);
    out.flush();
    if (!out) throw IoError("cannot write " + path + ": " + last_error());
    out.close();
    if (!out) throw IoError("cannot write " + path + ": " + last_error());
    std::error_code ec;
    fs::rename(temp, path, ec);
    if (ec) throw IoError("cannot write " + path + ": rename failed: " + ec.message());
  } catch (const IoError&) {
    discard_temp();
    throw;
  } catch (const std::exception& e) {
    discard_temp();
    throw IoError("cannot write " + path + ": " + e.what());
  }
}

std::string read_file(const std::string& path) { return read_input_file(path); }

}  // namespace ballast::io
