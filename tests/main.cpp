#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

int main(int argc, char* argv[]) {
  Catch::StringMaker<double>::precision = 17;  // show small relative errors instead of "0.0"
  return Catch::Session().run(argc, argv);
}
