// Shared by the libFuzzer targets (one fuzz_<name>.cpp each; docs/robustness.md). The readers take a
// path, so each input is written to a file in a per-process scratch folder (on tmpfs where there is
// one), named with the extension that selects the reader.
//
// The contract every target checks: a reader given any bytes returns or throws io::IoError (a bad
// file, one line naming it). Any other exception escapes the target and libFuzzer reports it, as it
// reports crashes, leaks, sanitizer findings, inputs slower than -timeout and allocations above
// -malloc_limit_mb.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "ballast/shape/io/io_error.h"

namespace ballast::fuzz {

// Created on first use, removed at exit (by the static's destructor, so that nothing refers to it after).
struct ScratchDir {
  std::string path;
  ScratchDir() {
    const std::string base =
        std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path().string();
    path = base + "/ballast-fuzz-" + std::to_string(::getpid());
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

inline const std::string& scratch_dir() {
  static const ScratchDir dir;
  return dir.path;
}

// The input as the file "input.<extension>" (rewritten for every input).
inline std::string as_file(const uint8_t* data, size_t size, const std::string& extension) {
  const std::string path = scratch_dir() + "/input." + extension;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

// Runs `read`; a bad file is an io::IoError, anything else escapes to libFuzzer.
template <class Read>
void only_io_errors(Read&& read) {
  try {
    read();
  } catch (const io::IoError&) {
  }
}

}  // namespace ballast::fuzz
