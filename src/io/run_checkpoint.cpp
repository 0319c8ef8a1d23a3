#include "io/run_checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/byte_codec.hpp"

namespace intrude {

namespace {

namespace fs = std::filesystem;

constexpr char kMagic[12] = {'I', 'N', 'T', 'R', 'U', 'D', 'E', '-', 'R', 'U', 'N', '\0'};
constexpr std::uint32_t kVersion = 2;  // 2: bodies carry their dynamics, force rows their speed

template <class P>
auto grain_arrays(P& p) {
  return std::array{&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                    &p.tx, &p.ty, &p.tz, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia};
}

// What the engine relies on: equal lengths, finite values, positive sizes, unique ids,
// contacts between grains that exist and bodies that exist.
template <class History>
void check_consistency(const ByteReader& r, const RunCheckpoint<History>& c) {
  const Particles& p = c.particles;
  const std::size_t n = p.id.size();
  for (const auto* a : grain_arrays(p)) {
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
  for (std::size_t k = 0; k < s.body_grain.size(); ++k) {
    if (!exists(s.body_grain[k]) || s.body_index[k] >= c.bodies.size()) r.fail("a contact names a grain or body that is absent");
  }
  for (const Body& b : c.bodies) {
    for (double v : {b.origin.x, b.origin.y, b.origin.z, b.axis.x, b.axis.y, b.axis.z, b.radius, b.half_angle, b.velocity.x,
                     b.velocity.y, b.velocity.z, b.angular_velocity.x, b.angular_velocity.y, b.angular_velocity.z}) {
      if (!std::isfinite(v)) r.fail("a body value is not a finite number");
    }
    const BodyDynamics& d = b.dynamics;
    for (double v : {d.mass_kg, d.inertia_kg_m2, d.applied_force_N.x, d.applied_force_N.y, d.applied_force_N.z, d.grain_force_N.x,
                     d.grain_force_N.y, d.grain_force_N.z, d.grain_torque_N_m.x, d.grain_torque_N_m.y, d.grain_torque_N_m.z}) {
      if (!std::isfinite(v)) r.fail("a body's dynamics hold a value that is not a finite number");
    }
    if (d.mass_kg < 0.0 || d.inertia_kg_m2 < 0.0) r.fail("a body has a negative mass or moment of inertia");
    if (d.guided > 1) r.fail("a body's guided flag is neither 0 nor 1");
    if (static_cast<unsigned>(b.shape) > static_cast<unsigned>(BodyShape::cone)) r.fail("a body has an unknown shape");
  }
}

}  // namespace

template <class History>
void write_run_checkpoint(const std::string& path, const RunCheckpoint<History>& c) {
  ByteWriter w;
  w.out.append(kMagic, sizeof(kMagic));
  w.value(kVersion);
  w.value<std::uint32_t>(sizeof(History));
  w.value(static_cast<std::uint32_t>(c.stage));
  w.text(c.fingerprint);
  w.value(c.v0_m_s);
  w.value(c.step);
  for (const auto* a : grain_arrays(c.particles)) w.array(*a);
  w.array(c.particles.id);
  w.array(c.particles.material);
  w.value(c.particles.next_id());
  w.array(c.contacts.pair_low);
  w.array(c.contacts.pair_high);
  w.array(c.contacts.pair_history);
  w.array(c.contacts.body_grain);
  w.array(c.contacts.body_index);
  w.array(c.contacts.body_history);
  w.array(c.bodies);
  w.text(c.payload);
  w.value(fnv1a(w.out.data(), w.out.size()));
  std::error_code ec;
  if (fs::exists(path, ec)) {
    fs::rename(path, path + ".previous", ec);
    if (ec) throw RunError("cannot keep the previous checkpoint " + path + ": " + ec.message());
  }
  write_file_atomically(path, w.out);
}

template <class History>
RunCheckpoint<History> read_run_checkpoint_from_bytes(const std::string& bytes, const std::string& name) {
  if (bytes.size() < sizeof(kMagic) + sizeof(std::uint64_t) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw InputError(name, "(checkpoint)", "is not an intrude run checkpoint");
  }
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof(stored), sizeof(stored));
  if (stored != fnv1a(bytes.data(), bytes.size() - sizeof(stored))) {
    throw InputError(name, "(checkpoint)", "is damaged: its checksum does not match (truncated or altered)");
  }
  ByteReader r(std::string_view(bytes).substr(sizeof(kMagic), bytes.size() - sizeof(kMagic) - sizeof(stored)), name);
  if (r.value<std::uint32_t>() != kVersion) r.fail("it has another format version");
  if (r.value<std::uint32_t>() != sizeof(History)) r.fail("it was written for another contact law");
  RunCheckpoint<History> c;
  const auto stage = r.value<std::uint32_t>();
  if (stage != static_cast<std::uint32_t>(RunStage::prepare) && stage != static_cast<std::uint32_t>(RunStage::intrusion)) {
    r.fail("it names an unknown stage");
  }
  c.stage = static_cast<RunStage>(stage);
  c.fingerprint = r.text();
  c.v0_m_s = r.value<double>();
  c.step = r.value<std::uint64_t>();
  for (auto* a : grain_arrays(c.particles)) *a = r.array<double>();
  c.particles.id = r.array<GrainId>();
  c.particles.material = r.array<std::uint8_t>();
  c.particles.set_next_id(r.value<GrainId>());
  c.contacts.pair_low = r.array<GrainId>();
  c.contacts.pair_high = r.array<GrainId>();
  c.contacts.pair_history = r.array<History>();
  c.contacts.body_grain = r.array<GrainId>();
  c.contacts.body_index = r.array<std::uint16_t>();
  c.contacts.body_history = r.array<History>();
  c.bodies = r.array<Body>();
  c.payload = r.text();
  if (!r.at_end()) r.fail("it has bytes after its last array");
  if (!std::isfinite(c.v0_m_s)) r.fail("its speed is not finite");
  check_consistency(r, c);
  return c;
}

template <class History>
RunCheckpoint<History> read_run_checkpoint(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "(checkpoint)", "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "(checkpoint)", "cannot be read");
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  if (in.bad()) throw InputError(path, "(checkpoint)", "cannot be read");
  return read_run_checkpoint_from_bytes<History>(bytes, path);
}

template <class History>
std::optional<RunCheckpoint<History>> read_newest_run_checkpoint(
    const std::string& path, const std::function<void(const RunCheckpoint<History>&)>& belongs, std::string* note) {
  const std::string previous = path + ".previous";
  std::error_code ec;
  const bool have_current = fs::exists(fs::symlink_status(path, ec)), have_previous = fs::exists(fs::symlink_status(previous, ec));
  if (!have_current && !have_previous) return std::nullopt;
  auto load = [&](const std::string& p) {
    RunCheckpoint<History> c = read_run_checkpoint<History>(p);
    if (belongs) belongs(c);
    return c;
  };
  if (have_current) {
    try {
      return load(path);
    } catch (const InputError& current_error) {
      if (!have_previous) throw;
      try {
        RunCheckpoint<History> c = load(previous);
        fs::rename(path, path + ".damaged", ec);
        if (note) *note = std::string(current_error.what()) + "; resuming from " + previous;
        return c;
      } catch (const InputError&) {
        throw InputError(current_error.key(), current_error.value(),
                         current_error.allowed() + " (and " + previous + " is not usable either)");
      }
    }
  }
  return load(previous);
}

void remove_run_checkpoints(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", ".previous", ".partial", ".damaged"}) fs::remove(path + suffix, ec);
}

#define INTRUDE_RUN_CHECKPOINT(H)                                                                               \
  template void write_run_checkpoint(const std::string&, const RunCheckpoint<H>&);                              \
  template RunCheckpoint<H> read_run_checkpoint_from_bytes(const std::string&, const std::string&);             \
  template RunCheckpoint<H> read_run_checkpoint(const std::string&);                                            \
  template std::optional<RunCheckpoint<H>> read_newest_run_checkpoint(                                          \
      const std::string&, const std::function<void(const RunCheckpoint<H>&)>&, std::string*);
INTRUDE_RUN_CHECKPOINT(HertzHistoryLaw::History)
INTRUDE_RUN_CHECKPOINT(HertzMindlinLaw::History)
#undef INTRUDE_RUN_CHECKPOINT

}  // namespace intrude
