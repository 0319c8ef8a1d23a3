#include "io/bed_checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/byte_codec.hpp"

namespace intrude {

namespace {

constexpr char kMagic[12] = {'I', 'N', 'T', 'R', 'U', 'D', 'E', '-', 'B', 'E', 'D', '\0'};
constexpr std::uint32_t kVersion = 1;

class Writer {
 public:
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void array(const std::vector<T>& v) {
    value<std::uint64_t>(v.size());
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string out;
};

class Reader {
 public:
  // `bytes` must outlive the reader.
  Reader(std::string_view bytes, std::string path) : data_(bytes), path_(std::move(path)) {}
  template <class T>
  T value() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, data_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> array() {
    const auto n = value<std::uint64_t>();
    if (n > (data_.size() - at_) / sizeof(T)) fail("an array runs past the end of the file");
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), data_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return v;
  }
  bool at_end() const { return at_ == data_.size(); }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(path_, "(checkpoint)", "is not usable: " + why); }

 private:
  void need(std::size_t n) const {
    if (data_.size() - at_ < n) fail("it is truncated");
  }
  std::string_view data_;
  std::string path_;
  std::size_t at_ = 0;
};

// Everything the engine relies on when it takes the bed: equal array lengths, finite positive
// sizes and masses, unique ids below next_id, and contacts between grains that exist.
template <class History>
void check_consistency(const Reader& r, const BedCheckpoint<History>& c) {
  const Particles& p = c.particles;
  const std::size_t n = p.id.size();
  for (const auto* a : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz, &p.tx, &p.ty,
                        &p.tz, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia}) {
    if (a->size() != n) r.fail("its grain arrays differ in length");
    for (double v : *a) {
      if (!std::isfinite(v)) r.fail("a grain value is not a finite number");
    }
  }
  if (p.material.size() != n) r.fail("its grain arrays differ in length");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(p.radius[i] > 0.0 && p.mass[i] > 0.0 && p.inv_mass[i] > 0.0 && p.inv_inertia[i] > 0.0)) {
      r.fail("a grain has a radius or mass that is not > 0");
    }
  }
  std::vector<GrainId> ids = p.id;
  std::sort(ids.begin(), ids.end());
  if (std::adjacent_find(ids.begin(), ids.end()) != ids.end()) r.fail("two grains share an id");
  if (!ids.empty() && ids.back() >= p.next_id()) r.fail("a grain id is not below the next free id");
  const auto exists = [&ids](GrainId g) { return std::binary_search(ids.begin(), ids.end(), g); };
  const SavedContacts<History>& s = c.contacts;
  if (s.pair_high.size() != s.pair_low.size() || s.pair_history.size() != s.pair_low.size() ||
      s.body_index.size() != s.body_grain.size() || s.body_history.size() != s.body_grain.size()) {
    r.fail("its contact arrays differ in length");
  }
  for (std::size_t k = 0; k < s.pair_low.size(); ++k) {
    if (!(s.pair_low[k] < s.pair_high[k] && exists(s.pair_low[k]) && exists(s.pair_high[k]))) {
      r.fail("a contact names a grain that is not in the bed");
    }
  }
  for (GrainId g : s.body_grain) {
    if (!exists(g)) r.fail("a contact names a grain that is not in the bed");
  }
}

}  // namespace

std::uint64_t bed_checkpoint_checksum(std::string_view bytes) { return fnv1a(bytes.data(), bytes.size()); }

template <class History>
void write_bed_checkpoint(const std::string& path, const BedCheckpoint<History>& c) {
  Writer w;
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
  w.array(std::vector<char>(c.fingerprint.begin(), c.fingerprint.end()));
  w.value(c.step);
  w.value(c.phi0);
  w.value(c.surface_z_m);
  w.value(c.settle_time_s);
  const Particles& p = c.particles;
  for (const auto* a : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz, &p.tx, &p.ty,
                        &p.tz, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia}) {
    w.array(*a);
  }
  w.array(p.id);
  w.array(p.material);
  w.value(p.next_id());
  w.array(c.contacts.pair_low);
  w.array(c.contacts.pair_high);
  w.array(c.contacts.pair_history);
  w.array(c.contacts.body_grain);
  w.array(c.contacts.body_index);
  w.array(c.contacts.body_history);
  w.value(fnv1a(w.out.data(), w.out.size()));
  write_file_atomically(path, w.out);
}

template <class History>
BedCheckpoint<History> read_bed_checkpoint_from_bytes(const std::string& bytes, const std::string& name) {
  if (bytes.size() < sizeof(kMagic) + sizeof(std::uint64_t) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw InputError(name, "(checkpoint)", "is not an intrude bed checkpoint");
  }
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof(stored), sizeof(stored));
  if (stored != fnv1a(bytes.data(), bytes.size() - sizeof(stored))) {
    throw InputError(name, "(checkpoint)", "is damaged: its checksum does not match");
  }
  Reader r(std::string_view(bytes).substr(sizeof(kMagic), bytes.size() - sizeof(kMagic) - sizeof(stored)), name);
  if (r.value<std::uint32_t>() != kVersion) r.fail("it has another format version");
  if (r.value<std::uint32_t>() != sizeof(History)) r.fail("it was written for another contact law");
  BedCheckpoint<History> c;
  const auto fingerprint = r.array<char>();
  c.fingerprint.assign(fingerprint.begin(), fingerprint.end());
  c.step = r.value<std::uint64_t>();
  c.phi0 = r.value<double>();
  c.surface_z_m = r.value<double>();
  c.settle_time_s = r.value<double>();
  Particles& p = c.particles;
  for (auto* a : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz, &p.tx, &p.ty,
                  &p.tz, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia}) {
    *a = r.array<double>();
  }
  p.id = r.array<GrainId>();
  p.material = r.array<std::uint8_t>();
  p.set_next_id(r.value<GrainId>());
  c.contacts.pair_low = r.array<GrainId>();
  c.contacts.pair_high = r.array<GrainId>();
  c.contacts.pair_history = r.array<History>();
  c.contacts.body_grain = r.array<GrainId>();
  c.contacts.body_index = r.array<std::uint16_t>();
  c.contacts.body_history = r.array<History>();
  if (!r.at_end()) r.fail("it has bytes after its last array");
  if (!std::isfinite(c.phi0) || !std::isfinite(c.surface_z_m) || !std::isfinite(c.settle_time_s)) {
    r.fail("its bed profile is not finite");
  }
  check_consistency(r, c);
  return c;
}

template <class History>
BedCheckpoint<History> read_bed_checkpoint(const std::string& path) {
  // Not a folder, and not a device that never ends (a link to /dev/zero would be read forever).
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "(checkpoint)", "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "(checkpoint)", "cannot be read");
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  if (in.bad()) throw InputError(path, "(checkpoint)", "cannot be read");
  return read_bed_checkpoint_from_bytes<History>(bytes, path);
}

template void write_bed_checkpoint(const std::string&, const BedCheckpoint<HertzHistoryLaw::History>&);
template void write_bed_checkpoint(const std::string&, const BedCheckpoint<HertzMindlinLaw::History>&);
template BedCheckpoint<HertzHistoryLaw::History> read_bed_checkpoint(const std::string&);
template BedCheckpoint<HertzMindlinLaw::History> read_bed_checkpoint(const std::string&);
template BedCheckpoint<HertzHistoryLaw::History> read_bed_checkpoint_from_bytes(const std::string&, const std::string&);
template BedCheckpoint<HertzMindlinLaw::History> read_bed_checkpoint_from_bytes(const std::string&, const std::string&);

}  // namespace intrude
