// The intrude executable: sub-commands, flags and exit codes (0 ok, 1 failure while running,
// 2 bad input with one line on stderr naming the key or flag).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <filesystem>
#include <iostream>
#include <chrono>
#include <optional>
#include <string_view>
#include <thread>

#include "app/analyze_command.hpp"
#include "app/export_lammps_command.hpp"
#include "app/fit_command.hpp"
#include "app/impact_command.hpp"
#include "app/predict_command.hpp"
#include "app/report_command.hpp"
#include "app/run_command.hpp"
#include "core/build_info.hpp"
#include "core/error.hpp"
#include "engine/exchange.hpp"
#if defined(INTRUDE_MPI)
#include <mpi.h>

#include "mpi/mpi_exchange.hpp"
#endif

namespace {

// The job's ranks (issue 30): in an MPI build, the ranks mpirun started, of which `intrude run`
// splits each run's grains over all; elsewhere, and in a job of one rank, none. The build owns
// MPI_Init and MPI_Finalize here.
class Ranks {
 public:
#if defined(INTRUDE_MPI)
  Ranks(int& argc, char**& argv) {
    MPI_Init(&argc, &argv);
    exchange_.emplace(MPI_COMM_WORLD);
  }
  ~Ranks() { MPI_Finalize(); }
  intrude::Exchange* exchange() { return exchange_->size() > 1 ? &*exchange_ : nullptr; }
#else
  Ranks(int&, char**&) {}
  intrude::Exchange* exchange() { return nullptr; }
#endif
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;
  // The one line of a failure, and its exit code. In a job of several ranks, a rank that fails
  // may be alone (its data) or one of all (the same input): rank 0 speaks first and takes the
  // job down; another rank waits a moment for it, then speaks and takes the job down itself,
  // so that the job never hangs and says its failure once.
  int fail(const std::string& line, int code) {
    intrude::Exchange* ranks = exchange();
    if (ranks != nullptr && !ranks->is_root()) std::this_thread::sleep_for(std::chrono::seconds(2));
    std::cerr << line << "\n";
#if defined(INTRUDE_MPI)
    if (ranks != nullptr) {
      std::cerr.flush();
      MPI_Abort(MPI_COMM_WORLD, code);
    }
#endif
    return code;
  }

 private:
#if defined(INTRUDE_MPI)
  std::optional<intrude::MpiExchange> exchange_;
#endif
};

// CLI11 reports an unknown sub-command only as a missing one; this names it instead. Empty if
// `first` is a sub-command or a help flag.
std::string unknown_command_message(CLI::App& app, std::string_view first) {
  if (first == "-h" || first == "--help" || first == "--help-all" || first == "--version") return "";
  std::string allowed;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    if (sub->get_name() == first) return "";
    allowed += (allowed.empty() ? "\"" : ", \"") + sub->get_name() + "\"";
  }
  return "command = " + std::string(first) + ": must be one of " + allowed + " (see intrude --help)";
}

// The message as one line: a TOML value or key may hold line breaks or other control characters.
std::string one_line(std::string_view message) {
  std::string out;
  for (char c : message) out += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
  return out;
}

// Flag checks that need no scenario, made before anything is read or written.
void check_run_flags(const intrude::RunOptions& o) {
  namespace fs = std::filesystem;
  if (o.out_dir) {
    std::error_code ec;
    if (fs::exists(*o.out_dir, ec) && !fs::is_directory(*o.out_dir, ec)) {
      throw intrude::InputError("--out", *o.out_dir, "is a file; --out needs a folder (new or holding results)");
    }
  }
  if (o.threads && (*o.threads < 0 || *o.threads > 1024)) {
    throw intrude::InputError("--threads", std::to_string(*o.threads), "must be in [0, 1024] (0 = all cores)");
  }
  if (o.slurm_ranks < 1 || o.slurm_ranks > 4096) {
    throw intrude::InputError("--slurm-ranks", std::to_string(o.slurm_ranks), "must be in [1, 4096]");
  }
  if (o.slurm_ranks > 1 && !o.slurm) throw intrude::InputError("--slurm-ranks", std::to_string(o.slurm_ranks), "goes with --slurm");
#if !defined(INTRUDE_MPI)
  if (o.slurm_ranks > 1) {
    throw intrude::InputError("--slurm-ranks", std::to_string(o.slurm_ranks),
                              "needs an MPI build of intrude (cmake -DINTRUDE_MPI=ON; scripts/test-mpi makes one in build/mpi)");
  }
#endif
  if (o.speed_index && *o.speed_index < 0) {
    throw intrude::InputError("--speed-index", std::to_string(*o.speed_index), "must be >= 0 (an entry of intruder.speeds)");
  }
}

// Every sub-command's options, filled by CLI11.
struct CommandLine {
  std::string impact_spec;
  intrude::RunOptions run;
  std::string analyze_dir;
  intrude::TraceOptions trace;
  std::optional<double> trace_phi0;
  std::string report_dir;
  bool report_quiet = false;
  intrude::ExportLammpsOptions exporting;
  intrude::FitOptions fitting;
  intrude::PredictOptions predicting;
  CLI::App *fit = nullptr, *predict = nullptr;
  CLI::App *impact = nullptr, *run_command = nullptr, *analyze = nullptr, *report = nullptr, *export_lammps = nullptr;
};

void add_run_command(CLI::App& app, CommandLine& c) {
  intrude::RunOptions& o = c.run;
  auto* run = c.run_command = app.add_subcommand("run", "Prepare the bed, drive the intruder at every speed, write the results");
  run->add_option("SCENARIO", o.scenario_path, "scenario (TOML)")->required();
  run->add_option("--out", o.out_dir, "result folder (default runs/<scenario stem>)");
  run->add_option("--threads", o.threads, "threads (0 = all cores)");
  run->add_option("--jobs", o.jobs, "speeds run at once from the one bed, sharing the threads");
  run->add_option("--set", o.overrides, "override a scenario key: --set gravity=4.9")->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  run->add_flag("--force", o.force, "start over in a folder that holds results");
  run->add_flag("--resume", o.resume, "continue in DIR: reuse its settled bed, skip finished speeds");
  run->add_flag("--quiet", o.quiet, "no progress line");
  run->add_flag("--prepare-only", o.prepare_only, "stop once the bed is settled and saved");
  run->add_option("--speed-index", o.speed_index, "run only this planned run: entry of intruder.speeds times realizations (0-based)");
  run->add_flag("--slurm", o.slurm, "write Slurm scripts (prepare job, then an array job of speeds) to DIR");
  run->add_option("--slurm-ranks", o.slurm_ranks, "with --slurm: each run's job is N MPI ranks (srun --mpi=pmix; an MPI build)");
  run->add_option("--virtual-ranks", o.virtual_ranks, "split each run's grains over N ranks, threads of this process (tests)")
      ->group("");
  run->add_flag("--list", o.list, "print the planned runs (the tasks --speed-index takes) with their costs, CSV, and stop");
  run->add_option("--rate", o.grain_steps_per_s, "with --list: grain-steps per second for the wall-time estimates");
}

void add_analyze_command(CLI::App& app, CommandLine& c) {
  intrude::TraceOptions& t = c.trace;
  auto* analyze = c.analyze = app.add_subcommand("analyze", "The paper's analysis of a study folder (or of a measured force trace)");
  analyze->add_option("DIR", c.analyze_dir, "result folder of intrude run (with --trace: where analysis/ goes)");
  analyze->add_option("--trace", t.csv_path, "a measured force trace: CSV with depth_m (or time_s) and force_N");
  analyze->add_option("--speed", t.v0_m_s, "with --trace: intrusion speed, m/s");
  analyze->add_option("--diameter", t.rod_diameter_m, "with --trace: rod diameter, m");
  analyze->add_option("--grain-diameter", t.grain_diameter_m, "with --trace: grain diameter, m (default 0.002)");
  analyze->add_option("--grain-density", t.grain_density_kg_m3, "with --trace: grain density, kg/m^3 (default 3000)");
  analyze->add_option("--friction", t.friction, "with --trace: grain friction coefficient (default 0.3)");
  analyze->add_option("--gravity", t.gravity_m_s2, "with --trace: gravity, m/s^2 (default 9.81)");
  analyze->add_option("--phi0", c.trace_phi0, "with --trace: the bed's packing fraction, if known");
}

void add_impact_command(CLI::App& app, CommandLine& c) {
  c.impact = app.add_subcommand("impact", "Two-body impact experiment; JSON result on stdout");
  c.impact->add_option("SPEC", c.impact_spec, "impact spec (TOML)")->required();
}

void add_report_and_export_commands(CLI::App& app, CommandLine& c) {
  c.report = app.add_subcommand("report", "Figures and report/index.html from DIR/analysis");
  c.report->add_option("DIR", c.report_dir, "result folder holding analysis/")->required();
  c.report->add_flag("--quiet", c.report_quiet, "print nothing on success");
  intrude::ExportLammpsOptions& e = c.exporting;
  auto* x = c.export_lammps = app.add_subcommand("export-lammps", "A study's settled bed as a LAMMPS data file and input script");
  x->add_option("SCENARIO", e.scenario_path, "the scenario that made the bed")->required();
  x->add_option("DIR", e.study_dir, "the study folder holding bed.checkpoint")->required();
  x->add_option("--out", e.out_dir, "where bed.data and in.intrude go (default DIR/lammps)");
  x->add_option("--speed", e.v0_m_s, "rod speed in the script, m/s (default 1)");
  x->add_option("--set", e.overrides, "the same overrides as given to intrude run")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

void add_model_commands(CLI::App& app, CommandLine& c) {
  intrude::FitOptions& f = c.fitting;
  c.fit = app.add_subcommand("fit", "The intrusion model's constants from analysed studies (docs/predictor.md)");
  c.fit->add_option("STUDY_DIR", f.study_dirs, "study folders analysed by intrude analyze")->required();
  c.fit->add_option("--out", f.out_path, "model file (default STUDY_DIR/model.json of the first study; rft_model.json with --rft)");
  c.fit->add_flag("--rft", f.rft, "Li et al.'s resistive-force map from path studies of plates (docs/rft.md)");
  c.fit->add_flag("--local", f.local, "with --rft: every leading patch of the runs' stress maps a sample, for any shape (docs/rft.md)");
  c.fit->add_option("--rod-study", f.rod_study, "with --rft: an analysed rod study; its alpha gives zeta = 4 alpha mu rho_g g / pi");
  intrude::PredictOptions& p = c.predicting;
  c.predict = app.add_subcommand("predict", "The model's force curve F(z) as CSV (depth_m,time_s,force_z_N), without the engine");
  c.predict->add_option("MODEL", p.model_path, "model file written by intrude fit")->required();
  c.predict->add_option("--speed", p.speed_m_s, "intrusion speed, m/s (required but for an RFT model)");
  c.predict->add_option("--scenario", p.scenario_path, "an RFT model: the scenario whose intruder and motion to predict (docs/rft.md)");
  c.predict->add_option("--set", p.overrides, "with --scenario: override a scenario key, as intrude run does")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  c.predict->add_option("--diameter", p.diameter_m, "rod or sphere diameter, m (default: the fitted one)");
  c.predict->add_option("--gravity", p.gravity_m_s2, "gravity, m/s^2 (default: the fitted one)");
  c.predict->add_option("--shape", p.shape, "rod, sphere or cone (default rod)");
  c.predict->add_option("--half-angle-deg", p.half_angle_deg, "cone half-angle, degrees (default 30)");
  c.predict->add_option("--max-depth", p.max_depth_m, "deepest row, m (default: the deepest fitted curve)");
  c.predict->add_flag("--band", p.band, "add force_low_N and force_high_N, the +- 1 sigma band");
  c.predict->add_option("--out", p.out_path, "CSV file (default stdout)");
}

// The parsed sub-command, run; throws InputError or RunError. Over several ranks only `run`
// runs: every other command is one process's work.
void dispatch(CommandLine& c, intrude::Exchange* ranks) {
  if (ranks != nullptr && !c.run_command->parsed()) {
    throw intrude::InputError("command", "(under mpirun, " + std::to_string(ranks->size()) + " ranks)",
                              "only intrude run is split over ranks: run the others without mpirun");
  }
  if (c.impact->parsed()) {
    std::cout << intrude::run_impact_file(c.impact_spec).dump(2) << "\n";
  } else if (c.run_command->parsed()) {
    check_run_flags(c.run);
    intrude::run_study(c.run, ranks);
  } else if (c.analyze->parsed()) {
    if (c.trace.csv_path.empty()) {
      if (c.analyze_dir.empty()) throw intrude::InputError("DIR", "(missing)", "give the result folder of intrude run");
      intrude::analyze_study(c.analyze_dir);
      return;
    }
    if (c.analyze->count("--speed") == 0) throw intrude::InputError("--speed", "(missing)", "--trace needs the intrusion speed, m/s");
    if (c.analyze->count("--diameter") == 0) throw intrude::InputError("--diameter", "(missing)", "--trace needs the rod diameter, m");
    c.trace.out_dir = c.analyze_dir.empty() ? std::string(".") : c.analyze_dir;
    c.trace.phi0 = c.trace_phi0;
    intrude::analyze_trace(c.trace);
  } else if (c.report->parsed()) {
    intrude::write_report(c.report_dir, c.report_quiet);
  } else if (c.export_lammps->parsed()) {
    intrude::export_lammps(c.exporting);
  } else if (c.fit->parsed()) {
    intrude::fit_model(c.fitting);
  } else if (c.predict->parsed()) {
    intrude::predict_curve(c.predicting);
  }
}

void configure_allocator() {
#if defined(__GLIBC__)
  // One malloc arena for all threads: the list build's worker threads otherwise leave their
  // freed scratch in arenas of their own, resident (docs/performance.md: the peak at 1e6 grains
  // on 2 threads rose by 8 %). The step itself never allocates, so nothing contends.
  mallopt(M_ARENA_MAX, 1);
  // Blocks of 1 MiB and more straight from the system and back to it when freed: glibc's moving
  // threshold otherwise keeps freed large blocks resident (docs/performance.md).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  configure_allocator();
  Ranks ranks(argc, argv);
  CLI::App app{"intrude: discrete-element simulation of objects driven into granular beds"};
  const intrude::BuildInfo& build = intrude::build_info();
  app.set_version_flag("--version", fmt::format("intrude {}\ncommit {}\ncompiler {}\nflags {}", build.version, build.commit,
                                                build.compiler, build.flags));
  app.require_subcommand(0, 1);
  CommandLine c;
  add_impact_command(app, c);
  add_run_command(app, c);
  add_analyze_command(app, c);
  add_report_and_export_commands(app, c);
  add_model_commands(app, c);
  if (argc >= 2) {
    if (const std::string unknown = unknown_command_message(app, argv[1]); !unknown.empty()) {
      std::cerr << "intrude: " << unknown << "\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "intrude: " << e.what() << " (see intrude --help)\n";
    return 2;
  }
  if (app.get_subcommands().empty()) {
    std::cerr << "intrude: subcommand = (none): a command is needed: one of \"impact\", \"run\", \"analyze\", \"report\", \"export-lammps\", \"fit\", \"predict\" (see intrude --help)\n";
    return 2;
  }
  try {
    dispatch(c, ranks.exchange());
  } catch (const intrude::InputError& e) {
    return ranks.fail("intrude: " + one_line(e.what()), 2);
  } catch (const intrude::RunError& e) {
    return ranks.fail("intrude: " + one_line(e.what()), 1);
  } catch (const std::exception& e) {
    return ranks.fail("intrude: internal error: " + one_line(e.what()), 1);
  }
  return 0;
}
