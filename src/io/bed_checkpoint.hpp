#pragma once
// The settled bed on disk: every grain array, the active contact histories by grain ids, the
// step counter and the bed's measured profile, under a format version, a fingerprint of the
// scenario that made it, and a checksum over the contents. Written atomically.
#include <cstdint>
#include <string>

#include "core/particles.hpp"
#include "core/saved_contacts.hpp"

namespace intrude {

template <class History>
struct BedCheckpoint {
  std::string fingerprint;  // what made the bed (the scenario's bed-shaping keys)
  Particles particles;
  SavedContacts<History> contacts;
  std::uint64_t step = 0;
  double phi0 = 0.0, surface_z_m = 0.0, settle_time_s = 0.0;
};

template <class History>
void write_bed_checkpoint(const std::string& path, const BedCheckpoint<History>& checkpoint);

// Throws InputError (key = path) for a missing, truncated, altered or foreign file.
template <class History>
BedCheckpoint<History> read_bed_checkpoint(const std::string& path);

}  // namespace intrude
