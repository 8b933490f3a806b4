// Checkpoints: the whole state of a World (materials, shapes, bodies, contact states, clock, energy
// ledger) in a binary file, so that a restart continues the run bit for bit. Layout (little-endian,
// IEEE doubles): "BALLAST-CHECKPOINT", u32 version, then the sections in the order of checkpoint.cpp.
// Writes are atomic (a half-written checkpoint never replaces a good one).
#pragma once
#include <string>

#include "ballast/sim/world.h"

namespace ballast::sim {

inline constexpr unsigned kCheckpointVersion = 1;

void write_checkpoint(const World& world, const std::string& path);
// Errors (SimError): not a checkpoint, another version, truncated or inconsistent.
World read_checkpoint(const std::string& path);

}  // namespace ballast::sim
