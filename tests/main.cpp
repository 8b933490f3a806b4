#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "test_resources.h"

int main(int argc, char* argv[]) {
  Catch::StringMaker<double>::precision = 17;  // show small relative errors instead of "0.0"
  const int failed = Catch::Session().run(argc, argv);
  // A test that skipped (a resource absent: test_resources.h) is reported to ctest as skipped, not passed.
  if (failed == 0 && !ballast::test::skips().empty()) {
    std::cout << ballast::test::skips().size() << " skipped (exit code " << BALLAST_TEST_SKIP_CODE << ")\n";
    return BALLAST_TEST_SKIP_CODE;
  }
  return failed;
}
