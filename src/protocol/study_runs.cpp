#include <omp.h>

#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <fstream>
#include <thread>
#include <utility>

#include "core/build_info.hpp"
#include "core/error.hpp"
#include "engine/exchange.hpp"
#include "geometry/body_path.hpp"
#include "geometry/mesh_patches.hpp"
#include "geometry/plate_patches.hpp"
#include "geometry/solid_patches.hpp"
#include "io/atomic_file.hpp"
#include "io/vtu_writer.hpp"
#include "protocol/analysis_setup.hpp"
#include "protocol/checkpoint_clock.hpp"
#include "protocol/run_outputs.hpp"
#include "protocol/stage_codecs.hpp"
#include "protocol/study_stages.hpp"

namespace intrude {

namespace fs = std::filesystem;

namespace {

const char* shape_name(IntruderShape s) {
  switch (s) {
    case IntruderShape::rod: return "rod";
    case IntruderShape::sphere: return "sphere";
    case IntruderShape::cone: return "cone";
    case IntruderShape::plate: return "plate";
    case IntruderShape::mesh: return "mesh";
  }
  return "rod";
}

const char* mode_name(IntruderMode m) {
  switch (m) {
    case IntruderMode::constant_speed: return "constant-speed";
    case IntruderMode::free_flight: return "free-flight";
    case IntruderMode::constant_force: return "constant-force";
    case IntruderMode::path: return "path";
  }
  return "constant-speed";
}

// The stress map's patches of a plate's faces, a mesh's facets, or a rod's or sphere's surface
// cut about patch_m on a side. The rod's side goes up past the deepest its path takes the tip,
// by a diameter (start_gap above the surface at the start).
SurfacePatches stress_patches(const IntruderSpec& in, double patch_m) {
  switch (in.shape) {
    case IntruderShape::mesh: return mesh_patches(in.mesh);
    case IntruderShape::rod: {
      const double deepest = in.start_gap_m - BodyPath(in.path).extent().low.z;
      return rod_stress_patches(0.5 * in.diameter_m, deepest + in.diameter_m, patch_m);
    }
    case IntruderShape::sphere: return sphere_stress_patches(0.5 * in.diameter_m, patch_m);
    case IntruderShape::plate:
    case IntruderShape::cone: break;
  }
  return PlatePatches({0.5 * in.length_m, 0.5 * in.width_m, 0.5 * in.thickness_m}, patch_m).as_set();
}

}  // namespace

// One planned run, from a fresh copy of the bed (read back from bed.checkpoint, fresh or
// resumed alike, so a resumed study writes the same bytes as an uninterrupted one; each run
// reads it itself, so one engine per job is all the memory holds) or from its run checkpoint.
template <class Law>
void Study<Law>::run_speed(std::size_t k) {
  const PlannedRun& plan = runs_[k];
  const double v0 = plan.v0_m_s;
  const std::string& dir = plan.dir;
  Scenario run_scenario = sc_;
  run_scenario.intruder.max_depth_m = plan.max_depth_m;
  if (sc_.intruder.mode == IntruderMode::constant_force) run_scenario.intruder.forces_N = {plan.load_N};
  // The in-situ analysis follows a vertical rod's tip at constant speed on the z axis: in the
  // dynamic modes and for a plate it is not run (its probes are made with a nominal speed and
  // never called).
  const bool in_situ = in_situ_analysis(sc_.intruder);
  const double probe_v0 = v0 > 0.0 ? v0 : 1.0;
  if (writes()) fs::create_directories(o_.out / dir);
  if (o_.resume && finished(dir)) return;
  const double surface_z = bed_.surface_z_m;
  const TipDepth tip{intruder_index_, &sc_.intruder, surface_z};
  const AnalysisGeometry geometry = analysis_geometry(sc_, container_.domain, surface_z);
  StatisticsProbe statistics(tip, container_.domain, geometry.statistics, probe_v0, sc_.gravity_m_s2, sc_.analysis.sample_depth_m);
  FieldProbe fields(tip, container_.domain, geometry.statistics.axis, geometry.grid, geometry.statistics.kernel_width_m, probe_v0,
                    sc_.gravity_m_s2, sc_.intruder.diameter_m, sc_.analysis.field_t_tilde);
  const fs::path run_checkpoint = o_.out / dir / "run.checkpoint";
  double wall_before = 0.0;
  std::optional<IntrusionState> resume_state;
  std::optional<Engine<Law>> engine;
  std::vector<double> stress_state;
  if (run_resume_[k]) {
    RunCheckpoint<History>& c = *run_resume_[k];
    resume_state = decode_intrusion_state(c.payload, run_checkpoint.string(), statistics, fields, stress_state, wall_before);
    // A mesh is the scenario's, not the checkpoint's (geometry/body.hpp).
    for (Body& b : c.bodies) {
      if (b.shape == BodyShape::mesh) b.mesh = sc_.intruder.mesh.get();
    }
    engine.emplace(restored_engine(c.particles, c.bodies, c.contacts, c.step, plan.timestep_s, EngineFor::intrusion));
    run_resume_[k].reset();
  } else {
    BedCheckpoint<History> bed = read_bed_checkpoint<History>(bed_path_.string());
    shift_bed(bed.particles, container_.domain, plan.offset_x_m, plan.offset_y_m);
    engine.emplace(restored_engine(std::move(bed.particles), bodies_, bed.contacts, bed.step, plan.timestep_s, EngineFor::intrusion));
  }
  engine->set_threads(threads_per_job_);
  // Over ranks: how many grains each rank owns as the run starts (the split's balance).
  std::vector<double> own_grains_per_rank;
  if (split()) {
    own_grains_per_rank.assign(static_cast<std::size_t>(o_.ranks->size()), 0.0);
    for (const auto& [begin, end] : engine->own_grain_ranges()) own_grains_per_rank[static_cast<std::size_t>(o_.ranks->rank())] += static_cast<double>(end - begin);
    o_.ranks->max_in_place(std::span<double>(own_grains_per_rank));
  }
  // A plate, a mesh, a rod or a sphere on a path gets a stress map of its surface over the
  // steady half of each segment.
  std::optional<StressMapProbe> stress;
  if (sc_.intruder.prescribed_path() && sc_.intruder.shape != IntruderShape::cone) {
    const double start_s = static_cast<double>(resume_state ? resume_state->start_step : engine->step_count()) * plan.timestep_s;
    std::vector<std::pair<double, double>> windows;
    const auto& knots = sc_.intruder.path;
    for (std::size_t s = 0; s + 1 < knots.size(); ++s) {
      windows.emplace_back(start_s + 0.5 * (knots[s].time_s + knots[s + 1].time_s), start_s + knots[s + 1].time_s);
    }
    const double patch_m = sc_.analysis.stress_patch_m.value_or(2.0 * sc_.grains.diameter_m);
    stress.emplace(intruder_index_, stress_patches(sc_.intruder, patch_m), std::move(windows), plan.timestep_s);
    if (!stress_state.empty()) stress->restore(stress_state, run_checkpoint.string());
    engine->record_contacts_of(static_cast<int>(intruder_index_));
  } else if (!stress_state.empty()) {
    throw InputError(run_checkpoint.string(), "(a stress map)", "belongs to another scenario's run");
  }
  std::vector<Probe*> analysis_probes;
  if (in_situ) analysis_probes = {&statistics, &fields};
  if (stress) analysis_probes.push_back(&*stress);
  const auto t_run = WallClock::now();
  CheckpointClock clock(sc_.run, engine->time());
  const IntrusionBoundary<Law> at_boundary = [&](const Engine<Law>& e, const IntrusionState& st) {
    // Over ranks the checkpoint is a collective (the whole bed gathered at rank 0), so rank 0's
    // clock decides for all.
    double due = clock.due(e.time()) && writes() ? 1.0 : 0.0;
    if (split()) o_.ranks->max_in_place(std::span<double>(&due, 1));
    if (due == 0.0) return;
    const std::vector<Body> now(e.bodies().begin(), e.bodies().end());
    const std::string state = encode_intrusion_state(st, statistics, fields, stress ? &*stress : nullptr,
                                                         wall_before + seconds_since(t_run));
    if (split()) {
      const typename Engine<Law>::WholeBed whole = e.whole_bed(0);
      if (writes()) {
        write_run_checkpoint<History>(run_checkpoint.string(), {RunStage::intrusion, fp_.run, v0, e.step_count(), whole.particles,
                                                                whole.contacts, now, state});
      }
    } else {
      write_run_checkpoint<History>(run_checkpoint.string(),
                                    {RunStage::intrusion, fp_.run, v0, e.step_count(), e.particles(), e.saved_contacts(), now, state});
    }
    clock.taken(e.time());
  };
  const IntrusionResult r = drive_intruder<Law>(std::move(*engine), intruder_index_, run_scenario, v0, surface_z, [&](const IntrusionProgress& p) {
    if (jobs_ > 1) return;
    const double wall = seconds_since(t_run);
    if (!in_situ) {  // a dynamic run ends when its intruder stops: no estimate of when
      say_.show(fmt::format("intrude {}: depth {:.1f} mm, t = {:.4f} s (until the intruder stops, at most {:g} s), {:.0f} s", dir,
                            1e3 * p.depth_m, p.time_s, sc_.intruder.max_time_s, wall), false);
      return;
    }
    const double eta = p.fraction_done > 0.0 ? wall * (1.0 - p.fraction_done) / p.fraction_done : 0.0;
    say_.show(fmt::format("intrude {}: depth {:.1f} mm, t = {:.4f} s, {:.0f}% , ETA {:.0f} s", dir, 1e3 * p.depth_m, p.time_s,
                          100.0 * p.fraction_done, eta), false);
  }, [&](double depth, const StateView& state) {
    if (writes()) write_snapshot(o_.out / dir, depth, state);
  }, std::span<Probe* const>(analysis_probes), resume_state ? &*resume_state : nullptr, at_boundary);
  engine.reset();
  if (!writes()) return;
  const double wall = wall_before + seconds_since(t_run);
  {
    const std::lock_guard<std::mutex> lock(print_);
    say_.show(fmt::format("intrude {}: done in {:.0f} s ({:.3g} grain-steps/s)", dir, wall,
                          static_cast<double>(n_grains_ * r.steps) / std::max(wall, 1e-9)), true);
    say_.end_line();
  }
  write_run_outputs(plan, r, statistics, fields, wall, own_grains_per_rank);
  if (stress) write_stress_map(o_.out / dir, *stress);
  write_snapshot_collections(o_.out / dir);
  remove_run_checkpoints(run_checkpoint.string());
}

// stress_map.csv, and each window's patches as stress_w<segment>.vtu with stress.pvd.
template <class Law>
void Study<Law>::write_stress_map(const fs::path& dir, const StressMapProbe& stress) const {
  write_file_atomically((dir / "stress_map.csv").string(), stress_map_csv(stress, bed_.surface_z_m));
  std::vector<std::pair<double, std::string>> series;
  for (std::size_t w = 0; w < stress.done().size(); ++w) {
    const std::string name = fmt::format("stress_w{}.vtu", stress.done()[w].segment);
    write_file_atomically((dir / name).string(), stress_map_vtu(stress, w));
    series.emplace_back(stress.done()[w].to_s, name);
  }
  if (!series.empty()) write_file_atomically((dir / "stress.pvd").string(), pvd_collection(series));
}

// A snapshot: the grains, and the intruder's surface beside them (3 D of the rod above its
// tip), each with its time for ParaView.
template <class Law>
void Study<Law>::write_snapshot(const fs::path& dir, double depth, const StateView& state) const {
  write_file_atomically((dir / fmt::format("grains_depth_{:.4f}.vtu", depth)).string(), grains_vtu(state.particles(), state.time_s));
  const SurfaceMesh mesh = body_mesh(state.bodies[intruder_index_], 3.0 * sc_.intruder.diameter_m);
  write_file_atomically((dir / fmt::format("intruder_depth_{:.4f}.vtu", depth)).string(), surface_vtu(mesh, state.time_s));
}

// grains.pvd and intruder.pvd: a run's snapshots as two time series, from the files on disk
// (so that those of a stopped run's first part are in them too).
template <class Law>
void Study<Law>::write_snapshot_collections(const fs::path& dir) const {
  std::vector<std::pair<double, std::string>> grains, intruder;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const bool is_grains = name.rfind("grains_depth_", 0) == 0, is_intruder = name.rfind("intruder_depth_", 0) == 0;
    if ((!is_grains && !is_intruder) || entry.path().extension() != ".vtu") continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::string head(4096, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    const std::optional<double> t = vtu_time_value(head);
    if (t) (is_grains ? grains : intruder).emplace_back(*t, name);
  }
  if (grains.empty()) return;
  write_file_atomically((dir / "grains.pvd").string(), pvd_collection(grains));
  write_file_atomically((dir / "intruder.pvd").string(), pvd_collection(intruder));
}

template <class Law>
void Study<Law>::write_run_outputs(const PlannedRun& plan, const IntrusionResult& r, const StatisticsProbe& statistics,
                                   const FieldProbe& fields, double wall, const std::vector<double>& own_grains_per_rank) const {
  const fs::path dir = o_.out / plan.dir;
  const double surface_z = bed_.surface_z_m;
  write_file_atomically((dir / "force.csv").string(), force_csv(r.samples));
  write_file_atomically((dir / "statistics.csv").string(), statistics_csv(statistics.rows));
  for (const FieldFrame& f : fields.frames) {
    write_file_atomically((dir / field_file_name(f.t_tilde)).string(), field_csv(f.field, surface_z));
    write_file_atomically((dir / slice_file_name(f.t_tilde)).string(), slice_csv(f.slice));
  }
  write_file_atomically((dir / "frames.csv").string(), frames_index_csv(fields.frames));
  nlohmann::json run_json = {{"v0_m_s", plan.v0_m_s},
                                   {"shape", shape_name(sc_.intruder.shape)},
                                   {"diameter_m", sc_.intruder.diameter_m},
                                   {"gravity_m_s2", sc_.gravity_m_s2},
                                   {"friction", sc_.contact.friction},
                                   {"grain_density_kg_m3", sc_.grains.density_kg_m3},
                                   {"grain_diameter_m", sc_.grains.diameter_m},
                                   {"n_grains", n_grains_},
                                   {"timestep_s", plan.timestep_s},
                                   {"steps", r.steps},
                                   {"wall_s", wall},
                                   {"surface_z_m", surface_z},
                                   {"start_tip_z_m", r.start_tip_z_m},
                                   {"max_depth_m", plan.max_depth_m},
                                   {"realization", plan.realization},
                                   {"bed_offset_m", {plan.offset_x_m, plan.offset_y_m}},
                                   {"mode", mode_name(sc_.intruder.mode)},
                                   {"final_depth_m", r.samples.empty() ? 0.0 : r.samples.back().depth_m},
                                   {"stop_time_s", nullptr},
                                   {"speed_index", plan.index},
                                   {"bed_checksum", bed_checksum_},
                                   {"version", build_info().version},
                                   {"commit", build_info().commit}};
  if (!own_grains_per_rank.empty()) {
    nlohmann::json counts = nlohmann::json::array();
    for (double n : own_grains_per_rank) counts.push_back(static_cast<std::uint64_t>(n));
    run_json["own_grains_per_rank_at_start"] = counts;
  }
  if (sc_.run.rest_speed_m_s > 0.0) {
    // The resting share is of this process's steps: a resumed run's, of its last part.
    const RestSettings rest = rest_settings(sc_);
    run_json["rest"] = {{"speed_m_s", rest.speed_m_s}, {"buffer_m", rest.buffer_m}, {"resting_fraction", r.resting_fraction}};
  }
  if (sc_.intruder.shape == IntruderShape::plate) {
    run_json["length_m"] = sc_.intruder.length_m;
    run_json["width_m"] = sc_.intruder.width_m;
    run_json["thickness_m"] = sc_.intruder.thickness_m;
    run_json["attack_angle_deg"] = sc_.intruder.attack_angle_deg;
    if (!sc_.intruder.prescribed_path()) run_json["direction_deg"] = sc_.intruder.direction_deg;
  }
  if (sc_.intruder.tilt_deg != 0.0) run_json["tilt_deg"] = sc_.intruder.tilt_deg;
  if (!(sc_.intruder.spin_rad_s == Vec3{})) {
    run_json["angular_velocity_rad_s"] = {sc_.intruder.spin_rad_s.x, sc_.intruder.spin_rad_s.y, sc_.intruder.spin_rad_s.z};
    run_json["start_time_s"] = r.start_time_s;  // where the turning starts
  }
  if (sc_.intruder.prescribed_path()) {
    // The path as run: [t, vx, vy, vz, wx, wy, wz] per knot.
    nlohmann::json knots = nlohmann::json::array();
    for (const PathKnot& k : sc_.intruder.path) {
      knots.push_back({k.time_s, k.velocity_m_s.x, k.velocity_m_s.y, k.velocity_m_s.z, k.angular_velocity_rad_s.x,
                       k.angular_velocity_rad_s.y, k.angular_velocity_rad_s.z});
    }
    run_json["path"] = knots;
    run_json["start_time_s"] = r.start_time_s;
    run_json["sample_interval_s"] = sc_.intruder.sample_interval_s;
  }
  if (sc_.intruder.dynamic()) {
    // The final depth of a dynamic run is where the intruder first stopped (StopState).
    if (r.stop.stopped) {
      run_json["final_depth_m"] = r.stop.stop_depth_m;
      run_json["stop_time_s"] = r.stop.stop_time_s;
    }
    run_json["intruder_mass_kg"] = sc_.intruder.mass_kg;
    run_json["start_time_s"] = r.start_time_s;
    run_json["guided"] = sc_.intruder.guided;
    run_json["load_N"] = plan.load_N;
    run_json["peak_speed_m_s"] = r.stop.peak_speed_m_s;
    run_json["stopped"] = r.stop.stopped != 0;
  }
  write_file_atomically((dir / "run.json").string(), run_json.dump(2) + "\n");
}

// Runs in waves of `jobs`; each run is independent of the others and of its thread count.
template <class Law>
void Study<Law>::run_all() {
  // The runs read the bed back from bed.checkpoint, each its own copy, so the study does not
  // hold the grains twice while it runs.
  bed_.particles = Particles{};
  bed_.contacts = SavedContacts<History>{};
  jobs_ = std::max(1, std::min<int>(o_.jobs, static_cast<int>(runs_.size())));
  threads_per_job_ = std::max(1, (sc_.threads > 0 ? sc_.threads : omp_get_max_threads()) / jobs_);
  for (std::size_t first = 0; first < runs_.size(); first += static_cast<std::size_t>(jobs_)) {
    const std::size_t last = std::min(runs_.size(), first + static_cast<std::size_t>(jobs_));
    if (last - first == 1) {
      run_speed(first);
      continue;
    }
    std::vector<std::exception_ptr> errors(last - first);
    std::vector<std::thread> workers;
    for (std::size_t k = first; k < last; ++k) {
      workers.emplace_back([&, k] {
        try {
          run_speed(k);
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
}

// The summary is the plan and the bed, written once the bed is ready and again after the
// runs, the same bytes each time: `intrude analyze` reads which runs are done from their
// folders (a partial study analyses). No wall times in it: summary.json is the same bytes for
// the same scenario and seed. Returns whether every planned run is done.
template <class Law>
bool Study<Law>::write_summary() const {
  if (!writes()) return false;
  nlohmann::json run_list = nlohmann::json::array();
  for (const PlannedRun& run : all_runs_) {
    const std::string& dir = run.dir;
    run_list.push_back({{"v0_m_s", run.v0_m_s}, {"load_N", run.load_N}, {"realization", run.realization}, {"dir", dir}, {"force_csv", dir + "/force.csv"},
                        {"run_json", dir + "/run.json"}, {"statistics_csv", dir + "/statistics.csv"},
                        {"frames_csv", dir + "/frames.csv"}});
  }
  const double surface_z = bed_.surface_z_m;
  nlohmann::json summary = {
      {"mode", mode_name(sc_.intruder.mode)},
      {"n_grains", n_grains_},
      {"bed_mass_kg", bed_mass_kg_},
      {"phi0", bed_.phi0},
      {"surface_z_m", surface_z},
      {"bed_json", "bed.json"},
      {"analysis_settings", settings_json(force_analysis_settings(sc_, surface_z))},
      {"analysis_geometry", geometry_json(analysis_geometry(sc_, container_.domain, surface_z), container_.domain)},
      {"runs", run_list},
      {"alpha_from", sc_.analysis.alpha_from.empty() ? nlohmann::json(nullptr) : nlohmann::json(sc_.analysis.alpha_from)},
      {"version", build_info().version},
      {"commit", build_info().commit}};
  // Only where it is off, so that the rod's summary keeps its bytes: intrude analyze then reads
  // the force curves alone.
  if (!sc_.intruder.dynamic() && !in_situ_analysis(sc_.intruder)) summary["in_situ_analysis"] = false;
  write_file_atomically((o_.out / "summary.json").string(), summary.dump(2) + "\n");
  return std::all_of(all_runs_.begin(), all_runs_.end(), [&](const PlannedRun& run) { return finished(run.dir); });
}

template class Study<HertzHistoryLaw>;
template class Study<HertzMindlinLaw>;

}  // namespace intrude
