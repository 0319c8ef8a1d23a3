#include "io/run_checkpoint.hpp"

#include <cmath>
#include <filesystem>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint_codec.hpp"

namespace intrude {

namespace {

namespace fs = std::filesystem;

constexpr char kMagic[12] = {'I', 'N', 'T', 'R', 'U', 'D', 'E', '-', 'R', 'U', 'N', '\0'};
// 2: bodies carry their dynamics, force rows their speed; 3: bodies their side axis and half
// size (the plate), force rows the reference point's position; 4: force rows the velocity,
// angular velocity and orientation (the path mode); 5: the intrusion's state a path plate's
// stress map; 6: bodies carry a (null) mesh pointer.
constexpr std::uint32_t kVersion = 6;

// The grains and contacts as for a bed (checkpoint_codec.hpp), then the bodies' own values.
template <class History>
void check_consistency(const ByteReader& r, const RunCheckpoint<History>& c) {
  check_grains_and_contacts(r, c.particles, c.contacts, c.bodies.size());
  for (const Body& b : c.bodies) {
    for (double v : {b.origin.x, b.origin.y, b.origin.z, b.axis.x, b.axis.y, b.axis.z, b.radius, b.half_angle, b.velocity.x,
                     b.velocity.y, b.velocity.z, b.angular_velocity.x, b.angular_velocity.y, b.angular_velocity.z, b.side_axis.x,
                     b.side_axis.y, b.side_axis.z, b.half_size.x, b.half_size.y, b.half_size.z}) {
      if (!std::isfinite(v)) r.fail("a body value is not a finite number");
    }
    const BodyDynamics& d = b.dynamics;
    for (double v : {d.mass_kg, d.inertia_kg_m2, d.applied_force_N.x, d.applied_force_N.y, d.applied_force_N.z, d.grain_force_N.x,
                     d.grain_force_N.y, d.grain_force_N.z, d.grain_torque_N_m.x, d.grain_torque_N_m.y, d.grain_torque_N_m.z}) {
      if (!std::isfinite(v)) r.fail("a body's dynamics hold a value that is not a finite number");
    }
    if (d.mass_kg < 0.0 || d.inertia_kg_m2 < 0.0) r.fail("a body has a negative mass or moment of inertia");
    if (d.guided > 1) r.fail("a body's guided flag is neither 0 nor 1");
    if (static_cast<unsigned>(b.shape) > static_cast<unsigned>(BodyShape::mesh)) r.fail("a body has an unknown shape");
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
  write_grains_and_contacts(w, c.particles, c.contacts);
  std::vector<Body> bodies = c.bodies;
  for (Body& b : bodies) b.mesh = nullptr;  // the scenario's, attached again on restore (geometry/body.hpp)
  w.array(bodies);
  w.text(c.payload);
  seal_checkpoint(w);
  std::error_code ec;
  if (fs::exists(path, ec)) {
    fs::rename(path, path + ".previous", ec);
    if (ec) throw RunError("cannot keep the previous checkpoint " + path + ": " + ec.message());
  }
  write_file_atomically(path, w.out);
}

template <class History>
RunCheckpoint<History> read_run_checkpoint_from_bytes(const std::string& bytes, const std::string& name) {
  ByteReader r = open_checkpoint(bytes, name, std::string_view(kMagic, sizeof(kMagic)), "run");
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
  read_grains_and_contacts(r, c.particles, c.contacts);
  c.bodies = r.array<Body>();
  for (Body& b : c.bodies) b.mesh = nullptr;
  c.payload = r.text();
  if (!r.at_end()) r.fail("it has bytes after its last array");
  if (!std::isfinite(c.v0_m_s)) r.fail("its speed is not finite");
  check_consistency(r, c);
  return c;
}

template <class History>
RunCheckpoint<History> read_run_checkpoint(const std::string& path) {
  return read_run_checkpoint_from_bytes<History>(read_checkpoint_file(path), path);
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
  // Temporaries a killed writer left (PATH.partial.PID, io/atomic_file.hpp).
  const fs::path file(path);
  const std::string prefix = file.filename().string() + ".partial.";
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.path().filename().string().rfind(prefix, 0) == 0) fs::remove(entry.path(), ec);
  }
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
