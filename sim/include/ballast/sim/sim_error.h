// Every failure of the simulator (bad scene, impossible setting, unstable run) is a SimError whose
// message names what was wrong, where (file, key, line, body) and what was expected, in one line.
#pragma once
#include <stdexcept>

namespace ballast::sim {

class SimError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ballast::sim
