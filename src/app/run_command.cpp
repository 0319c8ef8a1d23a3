#include "app/run_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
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
#include "io/scenario.hpp"
#include "io/vtu_writer.hpp"
#include "io/toml_section.hpp"
#include "protocol/analysis_probes.hpp"
#include "protocol/intrusion.hpp"
#include "protocol/laws.hpp"
#include "protocol/pour.hpp"

namespace intrude {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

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

std::string run_dir_name(double v0) { return fmt::format("v{:.3f}", v0); }

const char* shape_name(IntruderShape s) {
  switch (s) {
    case IntruderShape::rod: return "rod";
    case IntruderShape::sphere: return "sphere";
    case IntruderShape::cone: return "cone";
  }
  return "rod";
}

template <class Law>
void run_with_law(const Scenario& sc, const std::string& fingerprint, const fs::path& out, const RunOptions& o) {
  ProgressLine line(o.quiet);
  const Container container = make_container(sc);
  std::vector<Body> bodies = container.walls;
  const std::size_t intruder_index = bodies.size();
  // Parked far above the bed while it settles.
  bodies.push_back(make_intruder(sc.intruder, {0.0, 0.0, sc.container.height_m + 10.0 * sc.intruder.diameter_m}));

  using History = typename Law::History;
  const fs::path checkpoint_path = out / "bed.checkpoint";
  BedCheckpoint<History> checkpoint;
  if (o.resume && fs::exists(checkpoint_path)) {
    checkpoint = read_bed_checkpoint<History>(checkpoint_path.string());
    if (checkpoint.fingerprint != fingerprint) {
      throw InputError("--resume", checkpoint_path.string(),
                       "the checkpoint was made from a different scenario; use --force to start over");
    }
    line.show(fmt::format("prepare: reusing the settled bed in {}", checkpoint_path.string()), true);
    line.done();
  } else {
    const auto t_prep = Clock::now();
    SettledBed<Law> bed = pour_and_settle<Law>(sc, container, bodies, [&](const SettleProgress& p) {
      line.show(fmt::format("prepare: t = {:.3f} s, kinetic energy {:.2e} m g d per grain (target {:.0e}), {:.0f} s",
                            p.time_s, p.kinetic_energy_per_grain, sc.preparation.settled_kinetic_energy, seconds_since(t_prep)));
    });
    const double prep_wall = seconds_since(t_prep);
    line.show(fmt::format("prepare: settled after {:.3f} s simulated, {:.0f} s wall", bed.engine.time(), prep_wall), true);
    line.done();
    checkpoint = {fingerprint, bed.engine.particles(), bed.engine.saved_contacts(), bed.engine.step_count(),
                  bed.profile.phi_bulk, bed.profile.surface_z_m, bed.engine.time()};
    write_bed_checkpoint(checkpoint_path.string(), checkpoint);
    const nlohmann::json bed_json = {
        {"n_grains", checkpoint.particles.size()},
        {"phi0", checkpoint.phi0},
        {"phi0_uncertainty", bed.profile.phi_bulk_uncertainty},
        {"surface_z_m", checkpoint.surface_z_m},
        {"surface_definition", "height where the horizontally averaged packing fraction falls to phi0/2"},
        {"phi0_region", "from 3 grain diameters above the floor to 3 below the surface, whole cross-section"},
        {"settle_time_s", checkpoint.settle_time_s},
        {"preparation_wall_s", prep_wall},
        {"checkpoint", "bed.checkpoint"}};
    write_file_atomically((out / "bed.json").string(), bed_json.dump(2) + "\n");
  }
  const std::size_t n_grains = checkpoint.particles.size();
  const double surface_z = checkpoint.surface_z_m;
  if (surface_z - sc.intruder.max_depth_m < 3.0 * sc.grains.diameter_m) {
    throw RunError(fmt::format("the settled bed's surface is at {:.4g} m: intruder.max_depth = {:g} m would come within "
                               "3 grain diameters of the floor", surface_z, sc.intruder.max_depth_m));
  }
  // Every run starts from the bed as read back from the checkpoint, fresh or resumed alike, so
  // a resumed study writes the same bytes as an uninterrupted one.
  EngineSettings settings;
  settings.timestep_s = sc.run.timestep_s;
  settings.gravity = {0.0, 0.0, -sc.gravity_m_s2};
  settings.skin_m = sc.run.skin_m;
  settings.threads = sc.threads;
  Engine<Law> settled(checkpoint.particles, container.domain, bodies, grain_laws<Law>(sc, bodies.size()), settings);
  settled.restore(checkpoint.contacts, checkpoint.step);

  if (o.prepare_only) return;
  std::vector<double> speeds = sc.intruder.speeds_m_s;
  if (o.speed_index) {
    if (*o.speed_index < 0 || static_cast<std::size_t>(*o.speed_index) >= speeds.size()) {
      throw InputError("--speed-index", std::to_string(*o.speed_index),
                       fmt::format("must be in [0, {}] (one of intruder.speeds)", speeds.size() - 1));
    }
    speeds = {speeds[static_cast<std::size_t>(*o.speed_index)]};
  }
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(speeds.size())));
  const int threads_per_job = std::max(1, settled.settings().threads / jobs);
  std::mutex print;
  auto run_one = [&](std::size_t k) {
    const double v0 = speeds[k];
    const std::string dir = run_dir_name(v0);
    fs::create_directories(out / dir);
    if (o.resume && fs::exists(out / dir / "run.json") && fs::exists(out / dir / "force.csv")) return;
    Engine<Law> engine = settled;
    engine.set_threads(threads_per_job);
    const TipDepth tip{intruder_index, &sc.intruder, surface_z};
    const AnalysisGeometry geometry = analysis_geometry(sc, container.domain, surface_z);
    StatisticsProbe statistics(tip, container.domain, geometry.statistics, v0, sc.gravity_m_s2, sc.analysis.sample_depth_m);
    FieldProbe fields(tip, container.domain, geometry.statistics.axis, geometry.grid, geometry.statistics.kernel_width_m, v0,
                      sc.gravity_m_s2, sc.intruder.diameter_m, sc.analysis.field_t_tilde);
    Probe* const analysis_probes[] = {&statistics, &fields};
    const auto t_run = Clock::now();
    const IntrusionResult r = drive_intruder<Law>(std::move(engine), intruder_index, sc, v0, surface_z, [&](const IntrusionProgress& p) {
      if (jobs > 1) return;
      const double wall = seconds_since(t_run);
      const double eta = p.fraction_done > 0.0 ? wall * (1.0 - p.fraction_done) / p.fraction_done : 0.0;
      line.show(fmt::format("intrude v0 = {:g} m/s: depth {:.1f} mm, t = {:.4f} s, {:.0f}% , ETA {:.0f} s", v0,
                            1e3 * p.depth_m, p.time_s, 100.0 * p.fraction_done, eta));
    }, [&](double depth, const Particles& grains) {
      write_file_atomically((out / dir / fmt::format("grains_depth_{:.4f}.vtu", depth)).string(), grains_vtu(grains));
    }, analysis_probes);
    const double wall = seconds_since(t_run);
    {
      const std::lock_guard<std::mutex> lock(print);
      line.show(fmt::format("intrude v0 = {:g} m/s: done in {:.0f} s ({:.3g} grain-steps/s)", v0, wall,
                            static_cast<double>(n_grains * r.steps) / wall), true);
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
                                     {"max_depth_m", sc.intruder.max_depth_m}};
    write_file_atomically((out / dir / "run.json").string(), run_json.dump(2) + "\n");
  };
  // Speeds in waves of `jobs`; each run is independent of the others and of its thread count.
  for (std::size_t first = 0; first < speeds.size(); first += static_cast<std::size_t>(jobs)) {
    const std::size_t last = std::min(speeds.size(), first + static_cast<std::size_t>(jobs));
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
  for (double v0 : sc.intruder.speeds_m_s) {
    if (!fs::exists(out / run_dir_name(v0) / "run.json")) return;
  }
  nlohmann::json runs = nlohmann::json::array();
  for (double v0 : sc.intruder.speeds_m_s) {
    const std::string dir = run_dir_name(v0);
    runs.push_back({{"v0_m_s", v0}, {"dir", dir}, {"force_csv", dir + "/force.csv"}, {"run_json", dir + "/run.json"},
                    {"statistics_csv", dir + "/statistics.csv"}, {"frames_csv", dir + "/frames.csv"}});
  }
  // No wall times here: summary.json is the same bytes for the same scenario and seed.
  const nlohmann::json summary = {{"n_grains", n_grains},
                                  {"phi0", checkpoint.phi0},
                                  {"surface_z_m", surface_z},
                                  {"bed_json", "bed.json"},
                                  {"analysis_settings", settings_json(force_analysis_settings(sc))},
                                  {"analysis_geometry", geometry_json(analysis_geometry(sc, container.domain, surface_z), container.domain)},
                                  {"runs", runs}};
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
                            std::to_string(sc.intruder.speeds_m_s.size() - 1) + "\n" + exe + " run " + scenario +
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
  Scenario sc = parse_scenario(table);
  if (o.threads) {
    if (*o.threads < 0) throw InputError("--threads", std::to_string(*o.threads), "must be >= 0 (0 = all cores)");
    sc.threads = *o.threads;
  }
  if (o.jobs < 1) throw InputError("--jobs", std::to_string(o.jobs), "must be >= 1");
  if (o.resume && o.force) throw InputError("--resume", "(with --force)", "give one of --resume and --force");
  const fs::path out = o.out_dir ? fs::path(*o.out_dir) : fs::path("runs") / fs::path(o.scenario_path).stem();
  if (fs::exists(out) && !fs::is_empty(out) && !o.resume) {
    if (!o.force) {
      throw InputError("--out", out.string(), "already holds results; give --force to start over (or another --out)");
    }
    for (const auto& entry : fs::directory_iterator(out)) fs::remove_all(entry.path());
  }
  // What shapes the bed: everything but the speeds, depths, sampling and threads. A checkpoint
  // from the same fingerprint can serve any set of speeds.
  toml::table bed_keys = table;
  bed_keys.erase("threads");
  bed_keys.erase("analysis");
  if (auto* t = bed_keys["intruder"].as_table()) {
    for (const char* k : {"speeds", "max_depth", "start_gap"}) t->erase(k);
  }
  if (auto* t = bed_keys["run"].as_table()) {
    for (const char* k : {"sample_depth", "snapshot_depths"}) t->erase(k);
  }
  std::ostringstream fingerprint;
  fingerprint << bed_keys;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError("--out", out.string(), "cannot be created: " + ec.message());
  if (o.slurm) {
    write_slurm_scripts(o, sc, out);
    return;
  }
  if (sc.contact.law == ContactLawKind::hertz_history) run_with_law<HertzHistoryLaw>(sc, fingerprint.str(), out, o);
  else run_with_law<HertzMindlinLaw>(sc, fingerprint.str(), out, o);
}

}  // namespace intrude
