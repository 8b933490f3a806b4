// For the targets of the simulator's readers (scene, configs, recordings, checkpoints): a bad file is
// a sim::InputError or an io::IoError (from a shape file a scene names); anything else escapes to
// libFuzzer.
#pragma once
#include "ballast/sim/sim_error.h"
#include "fuzz_support.h"

namespace ballast::fuzz {

template <class Read>
void only_input_errors(Read&& read) {
  try {
    read();
  } catch (const sim::InputError&) {
  } catch (const io::IoError&) {
  }
}

}  // namespace ballast::fuzz
