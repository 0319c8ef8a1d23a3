#include "protocol/study_stages.hpp"

#include <fmt/format.h>

#include <string_view>
#include <utility>

#include "core/build_info.hpp"
#include "core/error.hpp"
#include "engine/exchange.hpp"
#include "io/atomic_file.hpp"
#include "protocol/bed_file.hpp"
#include "protocol/checkpoint_clock.hpp"
#include "protocol/laws.hpp"
#include "protocol/rain.hpp"
#include "protocol/run_outputs.hpp"
#include "protocol/scenario_physics.hpp"
#include "protocol/stage_codecs.hpp"

namespace intrude {

namespace fs = std::filesystem;

namespace {

// The rain's estimate of what is left: the deposit's cost grows with the grains already in the
// bed, so with a fraction f of them in after wall time w the whole deposit takes about w / f^2,
// and the stages after it took 0.7 times the deposit on the finite-size study's beds
// (docs/scenario.md).
std::string deposit_eta(const SettleProgress& p, std::size_t n_total, double wall_s) {
  if (std::string_view(p.stage) != "rain" || p.n_grains == 0 || n_total == 0) return "";
  const double f = static_cast<double>(p.n_grains) / static_cast<double>(n_total);
  return fmt::format(", ETA {:.0f} s", std::max(0.0, 1.7 * wall_s / (f * f) - wall_s));
}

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

}  // namespace

template <class Law>
Study<Law>::Study(const Scenario& sc, const StudyFingerprints& fp, const StudyOptions& o)
    : sc_(sc), fp_(fp), o_(o), say_(o.report), container_(make_container(sc)), bodies_(container_.walls),
      bed_path_(o.out / "bed.checkpoint"), prepare_path_(o.out / "prepare.checkpoint") {
  intruder_index_ = bodies_.size();
  // Parked far above the bed while it settles.
  bodies_.push_back(make_intruder(sc.intruder, {0.0, 0.0, sc.container.height_m + 10.0 * sc.intruder.diameter_m}));
  settings_ = engine_settings(sc, container_);
  all_runs_ = plan_runs(sc);
  runs_ = all_runs_;
  if (o.run_index && !o.prepare_only) {
    if (*o.run_index < 0 || static_cast<std::size_t>(*o.run_index) >= runs_.size()) {
      throw InputError("--speed-index", std::to_string(*o.run_index),
                       fmt::format("must be in [0, {}] (one per entry of intruder.speeds and realization)", runs_.size() - 1));
    }
    runs_ = {runs_[static_cast<std::size_t>(*o.run_index)]};
  }
  if (split() && sc.run.rest_speed_m_s > 0.0) {
    throw InputError("run.rest_speed", fmt::format("{:g}", sc.run.rest_speed_m_s),
                     "must be 0 when a run is split over ranks (resting grains are not split yet: docs/mpi-design.md)");
  }
  if (split() && sc.run.rank_grid && (*sc.run.rank_grid)[0] * (*sc.run.rank_grid)[1] != o.ranks->size()) {
    throw InputError("run.rank_grid", fmt::format("[{}, {}]", (*sc.run.rank_grid)[0], (*sc.run.rank_grid)[1]),
                     fmt::format("must multiply to the rank count, {}", o.ranks->size()));
  }
  if (split() && o.jobs > 1) {
    throw InputError("--jobs", std::to_string(o.jobs), "must be 1 when the runs are split over ranks (one run at a time)");
  }
}

template <class Law>
bool Study<Law>::writes() const {
  return o_.ranks == nullptr || o_.ranks->is_root();
}

template <class Law>
bool Study<Law>::split() const {
  return o_.ranks != nullptr && o_.ranks->size() > 1;
}

template <class Law>
void Study<Law>::wait_for_writer() const {
  if (o_.ranks != nullptr) o_.ranks->wait_for_all();
}

// An engine restored from a checkpoint continues its trajectory bit for bit (Engine::restore).
// A checkpoint's reader cannot know how many materials the scenario has; the law table can.
template <class Law>
void Study<Law>::check_materials(const Particles& grains) const {
  const std::size_t n_materials = grain_laws<Law>(sc_, bodies_.size()).n_materials;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    if (grains.material[i] >= n_materials) {
      throw InputError("--resume",
                       fmt::format("(a checkpoint in {}: material {} of grain {})", o_.out.string(), grains.material[i], grains.id[i]),
                       fmt::format("every grain's material must be below {} (the scenario's materials)", n_materials));
    }
  }
}

template <class Law>
Engine<Law> Study<Law>::restored_engine(Particles grains, const std::vector<Body>& with_bodies,
                                        const SavedContacts<History>& contacts, std::uint64_t step,
                                        std::optional<double> timestep_s, EngineFor use) const {
  check_materials(grains);
  EngineSettings settings = settings_;
  if (timestep_s) settings.timestep_s = *timestep_s;
  if (use == EngineFor::intrusion) settings.rest = rest_settings(sc_);
  Engine<Law> e(std::move(grains), container_.domain, with_bodies, grain_laws<Law>(sc_, with_bodies.size()), settings);
  if (use == EngineFor::intrusion && split()) {
    e.decompose(*o_.ranks, sc_.run.rank_grid.value_or(std::array<int, 2>{0, 0}), sc_.run.rank_balance_load);
  }
  e.restore(contacts, step);
  return e;
}

template <class Law>
std::function<void(const RunCheckpoint<typename Law::History>&)> Study<Law>::belongs(const std::string& fingerprint,
                                                                                      RunStage stage, double v0) const {
  return [fingerprint, stage, v0](const RunCheckpoint<History>& c) {
    if (c.stage != stage || c.fingerprint != fingerprint || c.v0_m_s != v0) {
      throw InputError("--resume", "(checkpoint)", "the checkpoint was made from a different scenario; use --force to start over");
    }
  };
}

// Everything a resume reads is read and checked before anything is run or written.
template <class Law>
void Study<Law>::read_resume_points() {
  have_bed_ = o_.resume && fs::exists(bed_path_);
  if (have_bed_) {
    bed_ = read_bed_checkpoint<History>(bed_path_.string());
    if (bed_.fingerprint != fp_.bed) {
      throw InputError("--resume", bed_path_.string(), "the checkpoint was made from a different scenario; use --force to start over");
    }
  }
  run_resume_.assign(runs_.size(), std::nullopt);
  std::vector<std::string> notes(runs_.size());
  if (o_.resume && have_bed_ && !o_.prepare_only) {
    for (std::size_t k = 0; k < runs_.size(); ++k) {
      if (finished(runs_[k].dir)) continue;
      run_resume_[k] = read_newest_run_checkpoint<History>((o_.out / runs_[k].dir / "run.checkpoint").string(),
                                                           belongs(fp_.run, RunStage::intrusion, runs_[k].v0_m_s), &notes[k]);
    }
  }
  std::string prepare_note;
  if (o_.resume && !have_bed_) {
    prepare_resume_ = read_newest_run_checkpoint<History>(prepare_path_.string(), belongs(fp_.bed, RunStage::prepare, 0.0),
                                                          &prepare_note);
  }
  notes.push_back(prepare_note);
  for (const auto& n : notes) {
    if (!n.empty()) say_.warn(n);
  }
}

// bed.json first: a kill before the bed checkpoint is complete resumes the preparation and
// writes both again.
template <class Law>
void Study<Law>::write_bed_outputs(const BedProfile& profile, double prep_wall, nlohmann::json bed_json) {
  if (!writes()) return;
  bed_json.update({{"n_grains", bed_.particles.size()},
                   {"phi0", bed_.phi0},
                   {"phi0_uncertainty", profile.phi_bulk_uncertainty},
                   {"surface_z_m", bed_.surface_z_m},
                   {"surface_definition", "height where the horizontally averaged packing fraction falls to phi0/2"},
                   {"phi0_region", "from 3 grain diameters above the floor to 3 below the surface, whole cross-section"},
                   {"settle_time_s", bed_.settle_time_s},
                   {"preparation_wall_s", prep_wall},
                   {"checkpoint", "bed.checkpoint"},
                   {"version", build_info().version},
                   {"commit", build_info().commit}});
  write_file_atomically((o_.out / "bed.json").string(), bed_json.dump(2) + "\n");
  write_bed_checkpoint(bed_path_.string(), bed_);
  remove_run_checkpoints(prepare_path_.string());
}

template <class Law>
void Study<Law>::prepare_bed() {
  if (have_bed_) {
    if (writes()) remove_run_checkpoints(prepare_path_.string());  // left by a kill between the bed and their removal
    say_.show(fmt::format("prepare: reusing the settled bed in {}", bed_path_.string()), true);
    say_.end_line();
  } else if (!sc_.preparation.bed_file.empty()) {
    prepare_from_file();
  } else if (sc_.preparation.method == PreparationMethod::rain) {
    prepare_by_rain();
  } else {
    prepare_by_lattice();
  }
  wait_for_writer();  // bed.checkpoint, read back below and by every run
  n_grains_ = bed_.particles.size();
  bed_checksum_ = fmt::format("{:016x}", stored_bed_checkpoint_checksum(bed_path_.string()));
  for (double m : bed_.particles.mass) bed_mass_kg_ += m;
  if (bed_.surface_z_m - sc_.intruder.max_depth_m < 3.0 * sc_.grains.diameter_m) {
    throw RunError(fmt::format("the settled bed's surface is at {:.4g} m: intruder.max_depth = {:g} m would come within "
                               "3 grain diameters of the floor", bed_.surface_z_m, sc_.intruder.max_depth_m));
  }
  check_materials(bed_.particles);
}

template <class Law>
void Study<Law>::prepare_from_file() {
  const auto t_prep = WallClock::now();
  SettledBed<Law> bed = bed_from_file<Law>(sc_, container_, bodies_);
  const double prep_wall = seconds_since(t_prep);
  say_.show(fmt::format("prepare: read {} grains from {}", bed.engine.particles().size(), sc_.preparation.bed_file), true);
  say_.end_line();
  const BedProfile profile = bed.profile;
  bed_ = bed_checkpoint(fp_.bed, std::move(bed), 0.0);
  write_bed_outputs(profile, prep_wall, nlohmann::json{{"bed_file", sc_.preparation.bed_file},
                                                           {"replicate", {sc_.preparation.replicate_x, sc_.preparation.replicate_y}}});
}

template <class Law>
void Study<Law>::prepare_by_rain() {
  const auto t_prep = WallClock::now();
  double wall_before = 0.0;
  std::optional<Engine<Law>> engine;
  RainState state;
  if (prepare_resume_) {
    state = decode_rain_state(prepare_resume_->payload, prepare_path_.string(), wall_before);
    check_materials(prepare_resume_->particles);
    engine.emplace(rain_engine<Law>(sc_, container_, prepare_resume_->bodies, std::move(prepare_resume_->particles),
                                    prepare_resume_->contacts, prepare_resume_->step, state.phase));
    prepare_resume_.reset();
    say_.show(fmt::format("prepare: resuming the rain at t = {:.3f} s from {}", state.engine_start_s + engine->time(),
                          prepare_path_.string()), true);
    say_.end_line();
  } else {
    auto [fresh, fresh_state] = start_rain<Law>(sc_, container_, bodies_);
    engine.emplace(std::move(fresh));
    state = fresh_state;
  }
  CheckpointClock clock(sc_.run, state.engine_start_s + engine->time());
  const RainBoundary<Law> at_boundary = [&](const Engine<Law>& e, const RainState& st) {
    const double elapsed = st.engine_start_s + e.time();
    if (!writes() || !clock.due(elapsed)) return;
    const std::vector<Body> now(e.bodies().begin(), e.bodies().end());
    write_run_checkpoint<History>(prepare_path_.string(),
                                  {RunStage::prepare, fp_.bed, 0.0, e.step_count(), e.particles(), e.saved_contacts(), now,
                                   encode_rain_state(st, wall_before + seconds_since(t_prep))});
    clock.taken(elapsed);
  };
  const std::size_t n_total = bed_grain_count(sc_);
  const double settled = settled_speed_m_s(sc_);
  SettledBed<Law> bed = rain_and_settle(std::move(*engine), state, sc_, container_, [&](const SettleProgress& p) {
    say_.show(fmt::format("prepare ({}): t = {:.3f} s, {} of {} grains, rms speed {:.2e} m/s (target {:.1e}), {:.0f} s{}",
                          p.stage, p.time_s, p.n_grains, n_total, p.rms_speed_m_s, settled, seconds_since(t_prep),
                          deposit_eta(p, n_total, seconds_since(t_prep))), false);
  }, at_boundary);
  engine.reset();
  const double prep_wall = wall_before + seconds_since(t_prep);
  say_.show(fmt::format("prepare: settled after {:.3f} s simulated, {:.0f} s wall", bed.simulated_s, prep_wall), true);
  say_.end_line();
  const BedProfile profile = bed.profile;
  const double rms = bed.rms_speed_m_s, relax_peak = bed.relax_peak_rms_m_s;
  const double settle_time = bed.simulated_s;
  if (writes()) write_file_atomically((o_.out / "preparation.csv").string(), preparation_csv(bed.log, kRainStageNames));
  bed_ = bed_checkpoint(fp_.bed, std::move(bed), settle_time);
  bed_.step = 0;  // the preparation's engines ran other time steps: the intrusion's clock starts at 0
  write_bed_outputs(profile, prep_wall, nlohmann::json{{"method", "rain"}, {"rms_speed_m_s", rms}, {"settled_speed_m_s", settled},
                                                       {"relax_peak_rms_speed_m_s", relax_peak}});
}

template <class Law>
void Study<Law>::prepare_by_lattice() {
  const auto t_prep = WallClock::now();
  double wall_before = 0.0;
  std::optional<Engine<Law>> engine;
  SettleState state;
  if (prepare_resume_) {
    state = decode_settle_state(prepare_resume_->payload, prepare_path_.string(), wall_before);
    engine.emplace(restored_engine(prepare_resume_->particles, prepare_resume_->bodies, prepare_resume_->contacts,
                                   prepare_resume_->step));
    prepare_resume_.reset();
    say_.show(fmt::format("prepare: resuming at t = {:.3f} s from {}", engine->time(), prepare_path_.string()), true);
    say_.end_line();
  } else {
    engine.emplace(make_pour_engine<Law>(sc_, container_, bodies_));
    state = initial_settle_state(sc_, *engine);
  }
  CheckpointClock clock(sc_.run, engine->time());
  const SettleBoundary<Law> at_boundary = [&](const Engine<Law>& e, const SettleState& st) {
    if (!writes() || !clock.due(e.time())) return;
    const std::vector<Body> now(e.bodies().begin(), e.bodies().end());
    write_run_checkpoint<History>(prepare_path_.string(),
                                  {RunStage::prepare, fp_.bed, 0.0, e.step_count(), e.particles(), e.saved_contacts(), now,
                                   encode_settle_state(st, wall_before + seconds_since(t_prep))});
    clock.taken(e.time());
  };
  const double settled = settled_speed_m_s(sc_);
  SettledBed<Law> bed = settle(std::move(*engine), state, sc_, [&](const SettleProgress& p) {
    say_.show(fmt::format("prepare (lattice): t = {:.3f} s, rms speed {:.2e} m/s (target {:.1e}), {:.0f} s", p.time_s,
                          p.rms_speed_m_s, settled, seconds_since(t_prep)), false);
  }, at_boundary);
  engine.reset();
  const double prep_wall = wall_before + seconds_since(t_prep);
  say_.show(fmt::format("prepare: settled after {:.3f} s simulated, {:.0f} s wall", bed.engine.time(), prep_wall), true);
  say_.end_line();
  const BedProfile profile = bed.profile;
  const double settle_time = bed.engine.time();
  const double rms = bed.rms_speed_m_s;
  static constexpr const char* kLatticeStages[] = {"settle"};
  if (writes()) write_file_atomically((o_.out / "preparation.csv").string(), preparation_csv(bed.log, kLatticeStages));
  bed_ = bed_checkpoint(fp_.bed, std::move(bed), settle_time);
  write_bed_outputs(profile, prep_wall, nlohmann::json{{"method", "lattice"}, {"rms_speed_m_s", rms}, {"settled_speed_m_s", settled}});
}

template class Study<HertzHistoryLaw>;
template class Study<HertzMindlinLaw>;

}  // namespace intrude
