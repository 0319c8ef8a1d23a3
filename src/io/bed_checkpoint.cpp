#include "io/bed_checkpoint.hpp"

#include <cstring>
#include <fstream>
#include <type_traits>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace intrude {

namespace {

constexpr char kMagic[12] = {'I', 'N', 'T', 'R', 'U', 'D', 'E', '-', 'B', 'E', 'D', '\0'};
constexpr std::uint32_t kVersion = 1;

std::uint64_t fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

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
  Reader(std::string bytes, std::string path) : data_(std::move(bytes)), path_(std::move(path)) {}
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
    std::memcpy(v.data(), data_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return v;
  }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(path_, "(checkpoint)", "is not usable: " + why); }

 private:
  void need(std::size_t n) const {
    if (data_.size() - at_ < n) fail("it is truncated");
  }
  std::string data_;
  std::string path_;
  std::size_t at_ = 0;
};

}  // namespace

template <class History>
void write_bed_checkpoint(const std::string& path, const BedCheckpoint<History>& c) {
  Writer w;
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
BedCheckpoint<History> read_bed_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "(checkpoint)", "cannot be read");
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  if (bytes.size() < sizeof(kMagic) + sizeof(std::uint64_t) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw InputError(path, "(checkpoint)", "is not an intrude bed checkpoint");
  }
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof(stored), sizeof(stored));
  if (stored != fnv1a(bytes.data(), bytes.size() - sizeof(stored))) {
    throw InputError(path, "(checkpoint)", "is damaged: its checksum does not match");
  }
  Reader r(bytes.substr(sizeof(kMagic), bytes.size() - sizeof(kMagic) - sizeof(stored)), path);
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
  const std::size_t n = p.id.size();
  for (const auto* a : {&p.x, &p.vx, &p.wz, &p.tz, &p.inv_inertia}) {
    if (a->size() != n) r.fail("its grain arrays differ in length");
  }
  if (p.material.size() != n) r.fail("its grain arrays differ in length");
  c.contacts.pair_low = r.array<GrainId>();
  c.contacts.pair_high = r.array<GrainId>();
  c.contacts.pair_history = r.array<History>();
  c.contacts.body_grain = r.array<GrainId>();
  c.contacts.body_index = r.array<std::uint16_t>();
  c.contacts.body_history = r.array<History>();
  if (c.contacts.pair_high.size() != c.contacts.pair_low.size() || c.contacts.pair_history.size() != c.contacts.pair_low.size() ||
      c.contacts.body_index.size() != c.contacts.body_grain.size() || c.contacts.body_history.size() != c.contacts.body_grain.size()) {
    r.fail("its contact arrays differ in length");
  }
  return c;
}

template void write_bed_checkpoint(const std::string&, const BedCheckpoint<HertzHistoryLaw::History>&);
template void write_bed_checkpoint(const std::string&, const BedCheckpoint<HertzMindlinLaw::History>&);
template BedCheckpoint<HertzHistoryLaw::History> read_bed_checkpoint(const std::string&);
template BedCheckpoint<HertzMindlinLaw::History> read_bed_checkpoint(const std::string&);

}  // namespace intrude
