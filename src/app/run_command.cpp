#include "app/run_command.hpp"

#include <omp.h>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "analysis/force_analysis.hpp"
#include "app/analysis_setup.hpp"
#include "app/analyze_command.hpp"
#include "app/report_command.hpp"
#include "app/run_outputs.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/bed_checkpoint.hpp"
#include "io/byte_codec.hpp"
#include "io/run_checkpoint.hpp"
#include "io/scenario.hpp"
#include "protocol/scenario_physics.hpp"
#include "io/vtu_writer.hpp"
#include "io/toml_section.hpp"
#include "protocol/analysis_probes.hpp"
#include "protocol/intrusion.hpp"
#include "protocol/laws.hpp"
#include "protocol/bed_file.hpp"
#include "protocol/pour.hpp"
#include "protocol/rain.hpp"
#include "protocol/realizations.hpp"

namespace intrude {

namespace {

// The settled bed as its checkpoint, with the grains moved out of the engine rather than
// copied, and the engine's arrays freed: the preparation never holds the grains twice.
template <class Law>
BedCheckpoint<typename Law::History> bed_checkpoint(const std::string& fingerprint, SettledBed<Law>&& bed,
                                                    double settle_time_s) {
  BedCheckpoint<typename Law::History> c;
  c.fingerprint = fingerprint;
  c.contacts = bed.engine.saved_contacts();
  c.step = bed.engine.step_count();
  c.phi0 = bed.profile.phi_bulk;
  c.surface_z_m = bed.profile.surface_z_m;
  c.settle_time_s = settle_time_s;
  c.particles = bed.engine.release_particles();
  return c;
}

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The FNV-1a hash of a file's bytes, in hex; InputError (preparation.bed_file) if unreadable.
std::string file_content_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("preparation.bed_file", path, "cannot be opened");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return fmt::format("{:016x}", fnv1a(bytes.data(), bytes.size()));
}

// One progress line on stderr, rewritten in place at most twice a second.
class ProgressLine {
 public:
  explicit ProgressLine(bool quiet) : quiet_(quiet) {}
  void show(const std::string& text, bool force = false) {
    if (quiet_) return;
    if (!force && seconds_since(last_) < 0.5) return;
    last_ = Clock::now();
    std::fprintf(stderr, "\r%-100s", text.c_str());
    std::fflush(stderr);
  }
  void done() {
    if (!quiet_) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_;
  Clock::time_point last_ = Clock::now() - std::chrono::seconds(1);
};

const char* shape_name(IntruderShape s) {
  switch (s) {
    case IntruderShape::rod: return "rod";
    case IntruderShape::sphere: return "sphere";
    case IntruderShape::cone: return "cone";
  }
  return "rod";
}

// What a checkpoint must match: `bed` for the preparation and the settled bed, `run` for a
// speed's intrusion. Neither holds the keys that cannot change a trajectory (threads, the
// checkpoint intervals, the guards, the fault injection, the report).
struct Fingerprints {
  std::string bed, run;
};

// When the next checkpoint is due: at the first chunk boundary past each multiple of
// run.checkpoint_interval of simulated time, or run.checkpoint_wall_interval of wall time after
// the last one (or the start of this process).
class CheckpointClock {
 public:
  explicit CheckpointClock(const RunSpec& r, double sim_now)
      : every_(r.checkpoint_interval_s), wall_every_(r.checkpoint_wall_interval_s) {
    set_next(sim_now);
  }
  bool due(double sim_time) const {
    return (every_ > 0.0 && sim_time >= next_sim_) || (wall_every_ > 0.0 && seconds_since(last_) >= wall_every_);
  }
  void taken(double sim_time) {
    set_next(sim_time);
    last_ = Clock::now();
  }

 private:
  void set_next(double t) { next_sim_ = every_ > 0.0 ? (std::floor(t / every_) + 1.0) * every_ : INFINITY; }
  double every_, wall_every_, next_sim_ = INFINITY;
  Clock::time_point last_ = Clock::now();
};

std::string encode_settle_state(const SettleState& st, double wall_s) {
  ByteWriter w;
  w.value(st.fall_time_s);
  w.value(st.energy.min_energy_J);
  w.value(st.energy.peak_kinetic_J);
  w.array(st.log);
  w.value(wall_s);
  return w.out;
}

SettleState decode_settle_state(const std::string& payload, const std::string& name, double& wall_s) {
  ByteReader r(payload, name);
  SettleState st;
  st.fall_time_s = r.value<double>();
  st.energy.min_energy_J = r.value<double>();
  st.energy.peak_kinetic_J = r.value<double>();
  st.log = r.array<PreparationRow>();
  wall_s = r.value<double>();
  if (!r.at_end()) r.fail("its preparation state has trailing bytes");
  return st;
}

std::string encode_rain_state(const RainState& st, double wall_s) {
  ByteWriter w;
  w.value(static_cast<std::uint8_t>(st.stage));
  w.value(st.batches);
  w.value(st.deposit_chunks);
  w.value(st.engine_start_s);
  w.value(st.stage_start_s);
  w.value(st.phase.stiffness_factor);
  w.value(st.phase.friction);
  w.value(st.phase.timestep_s);
  w.value(st.energy.min_energy_J);
  w.value(st.energy.peak_kinetic_J);
  w.value(st.relax_peak_rms_m_s);
  w.array(st.log);
  w.value(wall_s);
  return w.out;
}

RainState decode_rain_state(const std::string& payload, const std::string& name, double& wall_s) {
  ByteReader r(payload, name);
  RainState st;
  const auto stage = r.value<std::uint8_t>();
  if (stage > static_cast<std::uint8_t>(RainStage::soft_quench)) r.fail("its rain stage is unknown");
  st.stage = static_cast<RainStage>(stage);
  st.batches = r.value<std::uint64_t>();
  st.deposit_chunks = r.value<std::uint64_t>();
  st.engine_start_s = r.value<double>();
  st.stage_start_s = r.value<double>();
  st.phase.stiffness_factor = r.value<double>();
  st.phase.friction = r.value<double>();
  st.phase.timestep_s = r.value<double>();
  st.energy.min_energy_J = r.value<double>();
  st.energy.peak_kinetic_J = r.value<double>();
  st.relax_peak_rms_m_s = r.value<double>();
  st.log = r.array<PreparationRow>();
  wall_s = r.value<double>();
  if (!r.at_end()) r.fail("its preparation state has trailing bytes");
  if (!(st.phase.timestep_s > 0.0 && st.phase.stiffness_factor > 0.0 && st.phase.stiffness_factor <= 1.0)) {
    r.fail("its preparation phase is inconsistent");
  }
  return st;
}

std::string encode_intrusion_state(const IntrusionState& st, const StatisticsProbe& statistics, const FieldProbe& fields,
                                   double wall_s) {
  ByteWriter w;
  w.value(st.start_tip_z_m);
  w.value(st.start_step);
  w.value(st.total_steps);
  w.value(st.done);
  w.value(st.sums);
  w.array(st.samples);
  w.value(st.snapshots_next);
  w.array(statistics.rows);
  w.value<std::uint64_t>(statistics.next_index());
  w.value<std::uint64_t>(fields.frames.size());
  for (const FieldFrame& f : fields.frames) {
    w.value(f.t_tilde);
    w.value(f.time_s);
    w.value(f.tip_depth_m);
    w.value(f.field.grid);
    w.array(f.field.cells);
    w.array(f.slice);
  }
  w.value<std::uint64_t>(fields.next_index());
  w.value(wall_s);
  return w.out;
}

IntrusionState decode_intrusion_state(const std::string& payload, const std::string& name, StatisticsProbe& statistics,
                                      FieldProbe& fields, double& wall_s) {
  ByteReader r(payload, name);
  IntrusionState st;
  st.start_tip_z_m = r.value<double>();
  st.start_step = r.value<std::uint64_t>();
  st.total_steps = r.value<std::uint64_t>();
  st.done = r.value<std::uint64_t>();
  st.sums = r.value<LoadSums>();
  st.samples = r.array<ForceSample>();
  st.snapshots_next = r.value<std::uint64_t>();
  statistics.rows = r.array<StatisticsRow>();
  statistics.resume_at(static_cast<std::size_t>(r.value<std::uint64_t>()));
  const auto n_frames = r.value<std::uint64_t>();
  if (n_frames > 100000) r.fail("it holds an implausible number of field frames");
  fields.frames.clear();
  for (std::uint64_t k = 0; k < n_frames; ++k) {
    FieldFrame f{};
    f.t_tilde = r.value<double>();
    f.time_s = r.value<double>();
    f.tip_depth_m = r.value<double>();
    f.field.grid = r.value<MeridianGrid>();
    f.field.cells = r.array<RegionSums>();
    f.slice = r.array<SliceGrain>();
    if (f.field.cells.size() != f.field.grid.n_r * f.field.grid.n_z) r.fail("a field frame does not fill its grid");
    fields.frames.push_back(std::move(f));
  }
  fields.resume_at(static_cast<std::size_t>(r.value<std::uint64_t>()));
  wall_s = r.value<double>();
  if (!r.at_end()) r.fail("its intrusion state has trailing bytes");
  if (st.done > st.total_steps || st.done == 0) r.fail("its step counters are inconsistent");
  return st;
}

template <class Law>
void run_with_law(const Scenario& sc, const Fingerprints& fp, const fs::path& out, const RunOptions& o) {
  ProgressLine line(o.quiet);
  const Container container = make_container(sc);
  std::vector<Body> bodies = container.walls;
  const std::size_t intruder_index = bodies.size();
  // Parked far above the bed while it settles.
  bodies.push_back(make_intruder(sc.intruder, {0.0, 0.0, sc.container.height_m + 10.0 * sc.intruder.diameter_m}));

  using History = typename Law::History;
  const EngineSettings settings = engine_settings(sc, container);
  // An engine restored from a checkpoint continues its trajectory bit for bit (Engine::restore).
  // A checkpoint's reader cannot know how many materials the scenario has; the law table can.
  auto check_materials = [&](const Particles& grains) {
    const std::size_t n_materials = grain_laws<Law>(sc, bodies.size()).n_materials;
    for (std::size_t i = 0; i < grains.size(); ++i) {
      if (grains.material[i] >= n_materials) {
        throw InputError("--resume", fmt::format("(a checkpoint in {}: material {} of grain {})", out.string(), grains.material[i], grains.id[i]),
                         fmt::format("every grain's material must be below {} (the scenario's materials)", n_materials));
      }
    }
  };
  auto restored_engine = [&](Particles grains, const std::vector<Body>& with_bodies,
                             const SavedContacts<History>& contacts, std::uint64_t step) {
    check_materials(grains);
    Engine<Law> e(std::move(grains), container.domain, with_bodies, grain_laws<Law>(sc, with_bodies.size()), settings);
    e.restore(contacts, step);
    return e;
  };
  auto belongs = [](const std::string& fingerprint, RunStage stage, double v0) {
    return [fingerprint, stage, v0](const RunCheckpoint<History>& c) {
      if (c.stage != stage || c.fingerprint != fingerprint || c.v0_m_s != v0) {
        throw InputError("--resume", "(checkpoint)", "the checkpoint was made from a different scenario; use --force to start over");
      }
    };
  };
  auto note = [&](const std::string& text) {
    if (!text.empty()) std::fprintf(stderr, "warning: %s\n", text.c_str());
  };

  const std::vector<PlannedRun> all_runs = plan_runs(sc);
  std::vector<PlannedRun> runs = all_runs;
  if (o.speed_index && !o.prepare_only) {
    if (*o.speed_index < 0 || static_cast<std::size_t>(*o.speed_index) >= runs.size()) {
      throw InputError("--speed-index", std::to_string(*o.speed_index),
                       fmt::format("must be in [0, {}] (one per entry of intruder.speeds and realization)", runs.size() - 1));
    }
    runs = {runs[static_cast<std::size_t>(*o.speed_index)]};
  }

  // Everything a resume reads is read and checked before anything is run or written.
  const fs::path checkpoint_path = out / "bed.checkpoint";
  const fs::path prepare_path = out / "prepare.checkpoint";
  BedCheckpoint<History> checkpoint;
  const bool have_bed = o.resume && fs::exists(checkpoint_path);
  if (have_bed) {
    checkpoint = read_bed_checkpoint<History>(checkpoint_path.string());
    if (checkpoint.fingerprint != fp.bed) {
      throw InputError("--resume", checkpoint_path.string(),
                       "the checkpoint was made from a different scenario; use --force to start over");
    }
  }
  auto finished = [&](const std::string& dir) { return fs::exists(out / dir / "run.json") && fs::exists(out / dir / "force.csv"); };
  std::vector<std::optional<RunCheckpoint<History>>> speed_resume(runs.size());
  std::vector<std::string> speed_notes(runs.size());
  if (o.resume && have_bed && !o.prepare_only) {
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const std::string& dir = runs[k].dir;
      if (finished(dir)) continue;
      speed_resume[k] = read_newest_run_checkpoint<History>((out / dir / "run.checkpoint").string(),
                                                            belongs(fp.run, RunStage::intrusion, runs[k].v0_m_s), &speed_notes[k]);
    }
  }
  std::optional<RunCheckpoint<History>> prepare_resume;
  std::string prepare_note;
  if (o.resume && !have_bed) {
    prepare_resume = read_newest_run_checkpoint<History>(prepare_path.string(), belongs(fp.bed, RunStage::prepare, 0.0),
                                                         &prepare_note);
  }
  for (const auto& n : speed_notes) note(n);
  note(prepare_note);

  // bed.json first: a kill before the bed checkpoint is complete resumes the preparation and
  // writes both again.
  auto write_bed_outputs = [&](const BedProfile& profile, double prep_wall, nlohmann::json bed_json) {
    bed_json.update({{"n_grains", checkpoint.particles.size()},
                     {"phi0", checkpoint.phi0},
                     {"phi0_uncertainty", profile.phi_bulk_uncertainty},
                     {"surface_z_m", checkpoint.surface_z_m},
                     {"surface_definition", "height where the horizontally averaged packing fraction falls to phi0/2"},
                     {"phi0_region", "from 3 grain diameters above the floor to 3 below the surface, whole cross-section"},
                     {"settle_time_s", checkpoint.settle_time_s},
                     {"preparation_wall_s", prep_wall},
                     {"checkpoint", "bed.checkpoint"}});
    write_file_atomically((out / "bed.json").string(), bed_json.dump(2) + "\n");
    write_bed_checkpoint(checkpoint_path.string(), checkpoint);
    remove_run_checkpoints(prepare_path.string());
  };
  if (have_bed) {
    remove_run_checkpoints(prepare_path.string());  // left by a kill between the bed and their removal
    line.show(fmt::format("prepare: reusing the settled bed in {}", checkpoint_path.string()), true);
    line.done();
  } else if (!sc.preparation.bed_file.empty()) {
    const auto t_prep = Clock::now();
    SettledBed<Law> bed = bed_from_file<Law>(sc, container, bodies);
    const double prep_wall = seconds_since(t_prep);
    line.show(fmt::format("prepare: read {} grains from {}", bed.engine.particles().size(), sc.preparation.bed_file), true);
    line.done();
    const BedProfile profile = bed.profile;
    checkpoint = bed_checkpoint(fp.bed, std::move(bed), 0.0);
    write_bed_outputs(profile, prep_wall, nlohmann::json{{"bed_file", sc.preparation.bed_file},
                                                             {"replicate", {sc.preparation.replicate_x, sc.preparation.replicate_y}}});
  } else if (sc.preparation.method == PreparationMethod::rain) {
    const auto t_prep = Clock::now();
    double wall_before = 0.0;
    std::optional<Engine<Law>> engine;
    RainState state;
    if (prepare_resume) {
      state = decode_rain_state(prepare_resume->payload, prepare_path.string(), wall_before);
      check_materials(prepare_resume->particles);
      engine.emplace(rain_engine<Law>(sc, container, prepare_resume->bodies, std::move(prepare_resume->particles),
                                      prepare_resume->contacts, prepare_resume->step, state.phase));
      prepare_resume.reset();
      line.show(fmt::format("prepare: resuming the rain at t = {:.3f} s from {}", state.engine_start_s + engine->time(),
                            prepare_path.string()), true);
      line.done();
    } else {
      auto [fresh, fresh_state] = start_rain<Law>(sc, container, bodies);
      engine.emplace(std::move(fresh));
      state = fresh_state;
    }
    CheckpointClock clock(sc.run, state.engine_start_s + engine->time());
    const RainBoundary<Law> at_boundary = [&](const Engine<Law>& e, const RainState& st) {
      const double elapsed = st.engine_start_s + e.time();
      if (!clock.due(elapsed)) return;
      const std::vector<Body> now(e.bodies().begin(), e.bodies().end());
      write_run_checkpoint<History>(prepare_path.string(),
                                    {RunStage::prepare, fp.bed, 0.0, e.step_count(), e.particles(), e.saved_contacts(), now,
                                     encode_rain_state(st, wall_before + seconds_since(t_prep))});
      clock.taken(elapsed);
    };
    const std::size_t n_total = bed_grain_count(sc);
    const double settled = settled_speed_m_s(sc);
    SettledBed<Law> bed = rain_and_settle(std::move(*engine), state, sc, container, [&](const SettleProgress& p) {
      line.show(fmt::format("prepare ({}): t = {:.3f} s, {} of {} grains, rms speed {:.2e} m/s (target {:.1e}), {:.0f} s",
                            p.stage, p.time_s, p.n_grains, n_total, p.rms_speed_m_s, settled, seconds_since(t_prep)));
    }, at_boundary);
    engine.reset();
    const double prep_wall = wall_before + seconds_since(t_prep);
    line.show(fmt::format("prepare: settled after {:.3f} s simulated, {:.0f} s wall", bed.simulated_s, prep_wall), true);
    line.done();
    const BedProfile profile = bed.profile;
    const double rms = bed.rms_speed_m_s, relax_peak = bed.relax_peak_rms_m_s;
    const double settle_time = bed.simulated_s;
    write_file_atomically((out / "preparation.csv").string(), preparation_csv(bed.log, kRainStageNames));
    checkpoint = bed_checkpoint(fp.bed, std::move(bed), settle_time);
    checkpoint.step = 0;  // the preparation's engines ran other time steps: the intrusion's clock starts at 0
    write_bed_outputs(profile, prep_wall, nlohmann::json{{"method", "rain"}, {"rms_speed_m_s", rms}, {"settled_speed_m_s", settled},
                                                         {"relax_peak_rms_speed_m_s", relax_peak}});
  } else {
    const auto t_prep = Clock::now();
    double wall_before = 0.0;
    std::optional<Engine<Law>> engine;
    SettleState state;
    if (prepare_resume) {
      state = decode_settle_state(prepare_resume->payload, prepare_path.string(), wall_before);
      engine.emplace(restored_engine(prepare_resume->particles, prepare_resume->bodies, prepare_resume->contacts,
                                     prepare_resume->step));
      prepare_resume.reset();
      line.show(fmt::format("prepare: resuming at t = {:.3f} s from {}", engine->time(), prepare_path.string()), true);
      line.done();
    } else {
      engine.emplace(make_pour_engine<Law>(sc, container, bodies));
      state = initial_settle_state(sc, *engine);
    }
    CheckpointClock clock(sc.run, engine->time());
    const SettleBoundary<Law> at_boundary = [&](const Engine<Law>& e, const SettleState& st) {
      if (!clock.due(e.time())) return;
      const std::vector<Body> now(e.bodies().begin(), e.bodies().end());
      write_run_checkpoint<History>(prepare_path.string(),
                                    {RunStage::prepare, fp.bed, 0.0, e.step_count(), e.particles(), e.saved_contacts(), now,
                                     encode_settle_state(st, wall_before + seconds_since(t_prep))});
      clock.taken(e.time());
    };
    const double settled = settled_speed_m_s(sc);
    SettledBed<Law> bed = settle(std::move(*engine), state, sc, [&](const SettleProgress& p) {
      line.show(fmt::format("prepare (lattice): t = {:.3f} s, rms speed {:.2e} m/s (target {:.1e}), {:.0f} s", p.time_s,
                            p.rms_speed_m_s, settled, seconds_since(t_prep)));
    }, at_boundary);
    engine.reset();
    const double prep_wall = wall_before + seconds_since(t_prep);
    line.show(fmt::format("prepare: settled after {:.3f} s simulated, {:.0f} s wall", bed.engine.time(), prep_wall), true);
    line.done();
    const BedProfile profile = bed.profile;
    const double settle_time = bed.engine.time();
    const double rms = bed.rms_speed_m_s;
    static constexpr const char* kLatticeStages[] = {"settle"};
    write_file_atomically((out / "preparation.csv").string(), preparation_csv(bed.log, kLatticeStages));
    checkpoint = bed_checkpoint(fp.bed, std::move(bed), settle_time);
    write_bed_outputs(profile, prep_wall, nlohmann::json{{"method", "lattice"}, {"rms_speed_m_s", rms}, {"settled_speed_m_s", settled}});
  }
  const std::size_t n_grains = checkpoint.particles.size();
  double bed_mass_kg = 0.0;
  for (double m : checkpoint.particles.mass) bed_mass_kg += m;
  const double surface_z = checkpoint.surface_z_m;
  if (surface_z - sc.intruder.max_depth_m < 3.0 * sc.grains.diameter_m) {
    throw RunError(fmt::format("the settled bed's surface is at {:.4g} m: intruder.max_depth = {:g} m would come within "
                               "3 grain diameters of the floor", surface_z, sc.intruder.max_depth_m));
  }
  check_materials(checkpoint.particles);
  if (o.prepare_only) return;
  // The runs read the bed back from bed.checkpoint, each its own copy, so the study does not
  // hold the grains twice while it runs.
  checkpoint.particles = Particles{};
  checkpoint.contacts = SavedContacts<History>{};
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(runs.size())));
  const int threads_per_job = std::max(1, (sc.threads > 0 ? sc.threads : omp_get_max_threads()) / jobs);
  std::mutex print;
  auto run_one = [&](std::size_t k) {
    const PlannedRun& plan = runs[k];
    const double v0 = plan.v0_m_s;
    const std::string& dir = plan.dir;
    Scenario run_scenario = sc;
    run_scenario.intruder.max_depth_m = plan.max_depth_m;
    fs::create_directories(out / dir);
    if (o.resume && finished(dir)) return;
    const TipDepth tip{intruder_index, &sc.intruder, surface_z};
    const AnalysisGeometry geometry = analysis_geometry(sc, container.domain, surface_z);
    StatisticsProbe statistics(tip, container.domain, geometry.statistics, v0, sc.gravity_m_s2, sc.analysis.sample_depth_m);
    FieldProbe fields(tip, container.domain, geometry.statistics.axis, geometry.grid, geometry.statistics.kernel_width_m, v0,
                      sc.gravity_m_s2, sc.intruder.diameter_m, sc.analysis.field_t_tilde);
    Probe* const analysis_probes[] = {&statistics, &fields};
    const fs::path run_checkpoint = out / dir / "run.checkpoint";
    double wall_before = 0.0;
    std::optional<IntrusionState> resume_state;
    std::optional<Engine<Law>> restored;
    if (speed_resume[k]) {
      RunCheckpoint<History>& c = *speed_resume[k];
      resume_state = decode_intrusion_state(c.payload, run_checkpoint.string(), statistics, fields, wall_before);
      restored.emplace(restored_engine(c.particles, c.bodies, c.contacts, c.step));
      speed_resume[k].reset();
    }
    // Every run starts from the bed as read back from bed.checkpoint, fresh or resumed alike,
    // so a resumed study writes the same bytes as an uninterrupted one. Each run reads it
    // itself: one engine per job is then all the memory holds.
    std::optional<Engine<Law>> fresh;
    if (!restored) {
      BedCheckpoint<History> bed = read_bed_checkpoint<History>(checkpoint_path.string());
      shift_bed(bed.particles, container.domain, plan.offset_x_m, plan.offset_y_m);
      fresh.emplace(restored_engine(std::move(bed.particles), bodies, bed.contacts, bed.step));
    }
    Engine<Law> engine = restored ? std::move(*restored) : std::move(*fresh);
    fresh.reset();
    restored.reset();
    engine.set_threads(threads_per_job);
    const auto t_run = Clock::now();
    CheckpointClock clock(sc.run, engine.time());
    const IntrusionBoundary<Law> at_boundary = [&](const Engine<Law>& e, const IntrusionState& st) {
      if (!clock.due(e.time())) return;
      const std::vector<Body> now(e.bodies().begin(), e.bodies().end());
      write_run_checkpoint<History>(run_checkpoint.string(),
                                    {RunStage::intrusion, fp.run, v0, e.step_count(), e.particles(), e.saved_contacts(), now,
                                     encode_intrusion_state(st, statistics, fields, wall_before + seconds_since(t_run))});
      clock.taken(e.time());
    };
    const IntrusionResult r = drive_intruder<Law>(std::move(engine), intruder_index, run_scenario, v0, surface_z, [&](const IntrusionProgress& p) {
      if (jobs > 1) return;
      const double wall = seconds_since(t_run);
      const double eta = p.fraction_done > 0.0 ? wall * (1.0 - p.fraction_done) / p.fraction_done : 0.0;
      line.show(fmt::format("intrude {}: depth {:.1f} mm, t = {:.4f} s, {:.0f}% , ETA {:.0f} s", dir,
                            1e3 * p.depth_m, p.time_s, 100.0 * p.fraction_done, eta));
    }, [&](double depth, const Particles& grains) {
      write_file_atomically((out / dir / fmt::format("grains_depth_{:.4f}.vtu", depth)).string(), grains_vtu(grains));
    }, analysis_probes, resume_state ? &*resume_state : nullptr, at_boundary);
    const double wall = wall_before + seconds_since(t_run);
    {
      const std::lock_guard<std::mutex> lock(print);
      line.show(fmt::format("intrude {}: done in {:.0f} s ({:.3g} grain-steps/s)", dir, wall,
                            static_cast<double>(n_grains * r.steps) / std::max(wall, 1e-9)), true);
      line.done();
    }
    write_file_atomically((out / dir / "force.csv").string(), force_csv(r.samples));
    write_file_atomically((out / dir / "statistics.csv").string(), statistics_csv(statistics.rows));
    for (const FieldFrame& f : fields.frames) {
      write_file_atomically((out / dir / field_file_name(f.t_tilde)).string(), field_csv(f.field, surface_z));
      write_file_atomically((out / dir / slice_file_name(f.t_tilde)).string(), slice_csv(f.slice));
    }
    write_file_atomically((out / dir / "frames.csv").string(), frames_index_csv(fields.frames));
    const nlohmann::json run_json = {{"v0_m_s", v0},
                                     {"shape", shape_name(sc.intruder.shape)},
                                     {"diameter_m", sc.intruder.diameter_m},
                                     {"gravity_m_s2", sc.gravity_m_s2},
                                     {"friction", sc.contact.friction},
                                     {"grain_density_kg_m3", sc.grains.density_kg_m3},
                                     {"grain_diameter_m", sc.grains.diameter_m},
                                     {"n_grains", n_grains},
                                     {"timestep_s", sc.run.timestep_s},
                                     {"steps", r.steps},
                                     {"wall_s", wall},
                                     {"surface_z_m", surface_z},
                                     {"start_tip_z_m", r.start_tip_z_m},
                                     {"max_depth_m", plan.max_depth_m},
                                     {"realization", plan.realization},
                                     {"bed_offset_m", {plan.offset_x_m, plan.offset_y_m}}};
    write_file_atomically((out / dir / "run.json").string(), run_json.dump(2) + "\n");
    remove_run_checkpoints(run_checkpoint.string());
  };
  // Speeds in waves of `jobs`; each run is independent of the others and of its thread count.
  for (std::size_t first = 0; first < runs.size(); first += static_cast<std::size_t>(jobs)) {
    const std::size_t last = std::min(runs.size(), first + static_cast<std::size_t>(jobs));
    if (last - first == 1) {
      run_one(first);
      continue;
    }
    std::vector<std::exception_ptr> errors(last - first);
    std::vector<std::thread> workers;
    for (std::size_t k = first; k < last; ++k) {
      workers.emplace_back([&, k] {
        try {
          run_one(k);
        } catch (...) {
          errors[k - first] = std::current_exception();
        }
      });
    }
    for (auto& w : workers) w.join();
    for (auto& e : errors) {
      if (e) std::rethrow_exception(e);
    }
  }
  // The summary appears once every speed is done (with --speed-index, by whichever task ends last).
  for (const PlannedRun& run : all_runs) {
    if (!fs::exists(out / run.dir / "run.json")) return;
  }
  nlohmann::json run_list = nlohmann::json::array();
  for (const PlannedRun& run : all_runs) {
    const std::string& dir = run.dir;
    run_list.push_back({{"v0_m_s", run.v0_m_s}, {"realization", run.realization}, {"dir", dir}, {"force_csv", dir + "/force.csv"},
                        {"run_json", dir + "/run.json"}, {"statistics_csv", dir + "/statistics.csv"},
                        {"frames_csv", dir + "/frames.csv"}});
  }
  // No wall times here: summary.json is the same bytes for the same scenario and seed.
  const nlohmann::json summary = {{"n_grains", n_grains},
                                  {"bed_mass_kg", bed_mass_kg},
                                  {"phi0", checkpoint.phi0},
                                  {"surface_z_m", surface_z},
                                  {"bed_json", "bed.json"},
                                  {"analysis_settings", settings_json(force_analysis_settings(sc, surface_z))},
                                  {"analysis_geometry", geometry_json(analysis_geometry(sc, container.domain, surface_z), container.domain)},
                                  {"runs", run_list}};
  write_file_atomically((out / "summary.json").string(), summary.dump(2) + "\n");
  analyze_study(out.string());
  if (sc.analysis.report) write_report(out.string(), o.quiet);
}

// Two Slurm scripts: one job prepares the bed, then an array job runs one speed per task from
// the shared bed (each task resumes in the same folder with --speed-index).
void write_slurm_scripts(const RunOptions& o, const Scenario& sc, const fs::path& out) {
  const std::string exe = fs::absolute(fs::read_symlink("/proc/self/exe")).string();
  const std::string scenario = fs::absolute(o.scenario_path).string();
  const std::string dir = fs::absolute(out).string();
  std::string sets;
  for (const auto& s : o.overrides) sets += " --set '" + s + "'";
  const std::string head = "#!/bin/bash\n#SBATCH --cpus-per-task=" + std::to_string(sc.threads > 0 ? sc.threads : 8) +
                           "\n#SBATCH --time=24:00:00\n";
  write_file_atomically((out / "slurm-prepare.sh").string(),
                        head + "#SBATCH --job-name=intrude-prepare\n" + exe + " run " + scenario + " --out " + dir +
                            " --resume --prepare-only --quiet --threads \"$SLURM_CPUS_PER_TASK\"" + sets + "\n");
  write_file_atomically((out / "slurm-speeds.sh").string(),
                        head + "#SBATCH --job-name=intrude-speeds\n#SBATCH --array=0-" +
                            std::to_string(plan_runs(sc).size() - 1) + "\n" + exe + " run " + scenario +
                            " --out " + dir + " --resume --quiet --speed-index \"$SLURM_ARRAY_TASK_ID\" --threads \"$SLURM_CPUS_PER_TASK\"" +
                            sets + "\n");
  std::printf("wrote %s/slurm-prepare.sh and slurm-speeds.sh; submit with\n"
              "  jid=$(sbatch --parsable %s/slurm-prepare.sh) && sbatch --dependency=afterok:$jid %s/slurm-speeds.sh\n",
              dir.c_str(), dir.c_str(), dir.c_str());
}

}  // namespace

void run_study(const RunOptions& o) {
  toml::table table = parse_toml_file(o.scenario_path);
  for (const auto& assignment : o.overrides) apply_override(table, assignment);
  Scenario sc = load_scenario(table);
  if (o.threads) {
    if (*o.threads < 0) throw InputError("--threads", std::to_string(*o.threads), "must be >= 0 (0 = all cores)");
    sc.threads = *o.threads;
  }
  if (o.jobs < 1) throw InputError("--jobs", std::to_string(o.jobs), "must be >= 1");
  if (o.resume && o.force) throw InputError("--resume", "(with --force)", "give one of --resume and --force");
  const fs::path out = o.out_dir ? fs::path(*o.out_dir) : fs::path("runs") / fs::path(o.scenario_path).stem();
  // A bed file is read and checked against the container before anything is written.
  if (!sc.preparation.bed_file.empty()) read_bed_file(sc, make_container(sc));
  if (fs::exists(out) && !fs::is_empty(out) && !o.resume) {
    if (!o.force) {
      throw InputError("--out", out.string(), "already holds results; give --force to start over (or another --out)");
    }
    for (const auto& entry : fs::directory_iterator(out)) fs::remove_all(entry.path());
  }
  // What shapes a trajectory: everything but the threads, the checkpoint intervals, the guards
  // (they stop a run, they do not steer it), the fault injection and the report. The bed does
  // not depend on the speeds, depths and sampling either: a bed checkpoint serves any of them.
  toml::table run_keys = table;
  run_keys.erase("threads");
  if (auto* t = run_keys["run"].as_table()) {
    for (const char* k : {"checkpoint_interval", "checkpoint_wall_interval", "max_overlap", "allow_unsafe_timestep",
                          "inject_nan_at_step"}) {
      t->erase(k);
    }
  }
  if (auto* t = run_keys["analysis"].as_table()) t->erase("report");
  toml::table bed_keys = run_keys;
  if (auto* t = bed_keys["intruder"].as_table()) {
    for (const char* k : {"speeds", "max_depth", "max_depths", "start_gap", "realizations", "realization_depth"}) t->erase(k);
  }
  if (auto* t = bed_keys["run"].as_table()) {
    for (const char* k : {"sample_depth", "snapshot_depths"}) t->erase(k);
    // The rain runs its own time steps (t_c/10 at the rain's impact): run.timestep is the
    // intrusion's alone.
    if (sc.preparation.method == PreparationMethod::rain) t->erase("timestep");
  }
  // The in-situ analysis only watches the runs.
  bed_keys.erase("analysis");
  std::ostringstream bed_print, run_print;
  bed_print << bed_keys;
  run_print << run_keys;
  // A bed read from a file is that file's content, not its name.
  if (!sc.preparation.bed_file.empty()) {
    const std::string content_hash = file_content_hash(sc.preparation.bed_file);
    bed_print << "\nbed_file_fnv1a=" << content_hash;
    run_print << "\nbed_file_fnv1a=" << content_hash;
  }
  const Fingerprints fingerprints{bed_print.str(), run_print.str()};
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError("--out", out.string(), "cannot be created: " + ec.message());
  if (o.slurm) {
    write_slurm_scripts(o, sc, out);
    return;
  }
  if (sc.contact.law == ContactLawKind::hertz_history) run_with_law<HertzHistoryLaw>(sc, fingerprints, out, o);
  else run_with_law<HertzMindlinLaw>(sc, fingerprints, out, o);
}

}  // namespace intrude
