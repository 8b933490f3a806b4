// Errors of the simulator. Every message names what was wrong, where (file, key, line, body) and what
// was expected, in one line. Two kinds, so that a caller never sorts them by message text:
//   InputError  the input cannot be run: a bad scene or config, an impossible setting, a target the
//               sample cannot reach (the command line exits 2);
//   RunError    a run that started and then failed: non-finite state, energy blow-up, an unstable step
//               under `on_unstable = stop`; the state before the failing step has been kept (exit 1).
#pragma once
#include <stdexcept>

namespace ballast::sim {

class SimError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class InputError : public SimError {
 public:
  using SimError::SimError;
};

class RunError : public SimError {
 public:
  using SimError::SimError;
};

}  // namespace ballast::sim
