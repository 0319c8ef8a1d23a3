#include "io/bed_checkpoint.hpp"

#include <cmath>
#include <fstream>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint_codec.hpp"

namespace intrude {

namespace {

constexpr char kMagic[12] = {'I', 'N', 'T', 'R', 'U', 'D', 'E', '-', 'B', 'E', 'D', '\0'};
constexpr std::uint32_t kVersion = 1;

}  // namespace

std::uint64_t bed_checkpoint_checksum(std::string_view bytes) { return fnv1a(bytes.data(), bytes.size()); }

std::uint64_t stored_bed_checkpoint_checksum(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::uint64_t stored = 0;
  if (!in || in.tellg() < static_cast<std::streamoff>(sizeof(stored))) throw InputError(path, "(missing or truncated)", "must be a bed checkpoint");
  in.seekg(-static_cast<std::streamoff>(sizeof(stored)), std::ios::end);
  unsigned char bytes[sizeof(stored)];
  in.read(reinterpret_cast<char*>(bytes), sizeof(bytes));
  for (std::size_t i = 0; i < sizeof(bytes); ++i) stored |= static_cast<std::uint64_t>(bytes[i]) << (8 * i);  // little-endian
  return stored;
}

template <class History>
void write_bed_checkpoint(const std::string& path, const BedCheckpoint<History>& c) {
  ByteWriter w;
  // Sized once: grown by appending, the buffer would pass through twice the file's size.
  const Particles& grains = c.particles;
  const SavedContacts<History>& saved = c.contacts;
  w.out.reserve(1024 + c.fingerprint.size() +
                grains.size() * (19 * sizeof(double) + sizeof(GrainId) + sizeof(grains.material[0])) +
                saved.pair_low.size() * (2 * sizeof(GrainId) + sizeof(History)) +
                saved.body_grain.size() * (sizeof(GrainId) + sizeof(saved.body_index[0]) + sizeof(History)));
  w.out.append(kMagic, sizeof(kMagic));
  w.value(kVersion);
  w.value<std::uint32_t>(sizeof(History));
  w.text(c.fingerprint);
  w.value(c.step);
  w.value(c.phi0);
  w.value(c.surface_z_m);
  w.value(c.settle_time_s);
  write_grains_and_contacts(w, c.particles, c.contacts);
  seal_checkpoint(w);
  write_file_atomically(path, w.out);
}

template <class History>
BedCheckpoint<History> read_bed_checkpoint_from_bytes(const std::string& bytes, const std::string& name) {
  ByteReader r = open_checkpoint(bytes, name, std::string_view(kMagic, sizeof(kMagic)), "bed");
  if (r.value<std::uint32_t>() != kVersion) r.fail("it has another format version");
  if (r.value<std::uint32_t>() != sizeof(History)) r.fail("it was written for another contact law");
  BedCheckpoint<History> c;
  c.fingerprint = r.text();
  c.step = r.value<std::uint64_t>();
  c.phi0 = r.value<double>();
  c.surface_z_m = r.value<double>();
  c.settle_time_s = r.value<double>();
  read_grains_and_contacts(r, c.particles, c.contacts);
  if (!r.at_end()) r.fail("it has bytes after its last array");
  if (!std::isfinite(c.phi0) || !std::isfinite(c.surface_z_m) || !std::isfinite(c.settle_time_s)) {
    r.fail("its bed profile is not finite");
  }
  check_grains_and_contacts(r, c.particles, c.contacts);
  return c;
}

template <class History>
BedCheckpoint<History> read_bed_checkpoint(const std::string& path) {
  return read_bed_checkpoint_from_bytes<History>(read_checkpoint_file(path), path);
}

template void write_bed_checkpoint(const std::string&, const BedCheckpoint<HertzHistoryLaw::History>&);
template void write_bed_checkpoint(const std::string&, const BedCheckpoint<HertzMindlinLaw::History>&);
template BedCheckpoint<HertzHistoryLaw::History> read_bed_checkpoint(const std::string&);
template BedCheckpoint<HertzMindlinLaw::History> read_bed_checkpoint(const std::string&);
template BedCheckpoint<HertzHistoryLaw::History> read_bed_checkpoint_from_bytes(const std::string&, const std::string&);
template BedCheckpoint<HertzMindlinLaw::History> read_bed_checkpoint_from_bytes(const std::string&, const std::string&);

}  // namespace intrude
