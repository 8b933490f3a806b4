// Every failure of the simulator (bad scene, impossible setting, unstable run) is a SimError whose
// message names what was wrong, where (file, key, line, body) and what was expected, in one line.
#pragma once
#include <stdexcept>

namespace ballast::sim {

class SimError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run that started and then had to stop (NaN, energy blow-up, unstable step under `stop`); the
// state before the failing step has been saved. Input errors are plain SimErrors.
class RunStopped : public SimError {
 public:
  using SimError::SimError;
};

}  // namespace ballast::sim
