// Resources a test needs that may be absent, and what their absence means (the shell tests'
// counterpart is tests/cli/lib/resources.sh):
// - the shared folder beside the repository (../shared: real scans, peer packs): the test is skipped,
//   under CI too (CI has no ../shared);
// - a program scripts/setup.sh installs (gnuplot): under CI=true the test fails, since CI ran setup.sh;
//   elsewhere it is skipped.
// A skipped test prints "SKIPPED: why" and the runner (tests/main.cpp) then exits with
// BALLAST_TEST_SKIP_CODE, which ctest reports as skipped (SKIP_RETURN_CODE, tests/CMakeLists.txt):
// a check that did not run is never counted as passed.
#pragma once
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace ballast::test {

// The reasons of the skips in this process (catch_discover_tests runs one test case per process).
inline std::vector<std::string>& skips() {
  static std::vector<std::string> s;
  return s;
}

inline void skip(const std::string& why) {
  skips().push_back(why);
  std::cout << "SKIPPED: " << why << std::endl;
}

inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

// `relative` inside ../shared, or nullopt after skipping the test (the caller returns).
inline std::optional<std::filesystem::path> shared_path(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(BALLAST_SHARED_DIR) / relative;
  if (std::filesystem::exists(p)) return p;
  skip(p.string() + " is absent (the shared folder beside the repository)");
  return std::nullopt;
}

// Whether a program that scripts/setup.sh installs is present. Absent: under CI=true the test fails;
// elsewhere it is skipped and false returned (the caller returns).
inline bool installed(bool present, const std::string& program_and_package) {
  if (present) return true;
  if (in_ci()) FAIL(program_and_package << " is missing under CI=true (scripts/setup.sh installs it)");
  skip(program_and_package + " is not installed");
  return false;
}

}  // namespace ballast::test
