// Checkpoints: the whole state of a World (materials, contact model, shapes, bodies, contact states
// with the mechanisms' per-contact state, clock, energy ledger) in a binary file, so that a restart
// continues the run bit for bit. Layout (little-endian, IEEE doubles): "BALLAST-CHECKPOINT", u32
// version, the fingerprint of the scene it belongs to, the sections in the order of checkpoint.cpp,
// then a 64-bit FNV-1a checksum of every byte before it. Writes are atomic (a half-written checkpoint
// never replaces a good one); a damaged file (checksum), another version or another scene's
// checkpoint (fingerprint) is refused with one line.
#pragma once
#include <string>

#include "ballast/sim/world.h"

namespace ballast::sim {

inline constexpr unsigned kCheckpointVersion = 3;

void write_checkpoint(const World& world, const std::string& path, const std::string& fingerprint = "");
// Errors (InputError): not a checkpoint, another version, damaged (checksum), truncated or
// inconsistent, or (when `fingerprint` is not empty) written for another scene.
World read_checkpoint(const std::string& path, const std::string& fingerprint = "");

}  // namespace ballast::sim
