#pragma once
// The settled bed on disk: every grain array, the active contact histories by grain ids, the
// step counter and the bed's measured profile, under a format version, a fingerprint of the
// scenario that made it, and a checksum over the contents. Written atomically.
#include <cstdint>
#include <string>
#include <string_view>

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

// Throws InputError (key = path) for a missing, truncated, altered or foreign file, or one
// whose contents are inconsistent (array lengths, ids, non-finite or non-positive values).
template <class History>
BedCheckpoint<History> read_bed_checkpoint(const std::string& path);

// The same from the file's bytes; `name` stands for the path in messages (for tools and fuzzing).
template <class History>
BedCheckpoint<History> read_bed_checkpoint_from_bytes(const std::string& bytes, const std::string& name);

// The checksum stored in a checkpoint's last 8 bytes, over all the bytes before them.
std::uint64_t bed_checkpoint_checksum(std::string_view bytes);

// That stored checksum read from the file's last 8 bytes, unchecked: the bed's identity in
// run.json (`bed_checksum`), cheap enough for a 100 MB bed. InputError for a missing file.
std::uint64_t stored_bed_checkpoint_checksum(const std::string& path);

}  // namespace intrude
