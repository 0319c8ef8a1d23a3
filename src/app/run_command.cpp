#include "app/run_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/analyze_command.hpp"
#include "app/report_command.hpp"
#include "app/slurm_scripts.hpp"
#include "app/task_list.hpp"
#include "core/error.hpp"
#include "engine/exchange.hpp"
#include "engine/thread_exchange.hpp"
#include "io/folder_lock.hpp"
#include "io/scenario.hpp"
#include "io/scenario_fingerprint.hpp"
#include "io/toml_section.hpp"
#include "protocol/bed_file.hpp"
#include "protocol/pour.hpp"
#include "protocol/realizations.hpp"
#include "protocol/scenario_physics.hpp"
#include "protocol/study.hpp"

namespace intrude {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// One progress line on stderr, rewritten in place at most twice a second.
class ProgressLine {
 public:
  explicit ProgressLine(bool quiet) : quiet_(quiet) {}
  void show(const std::string& text, bool now) {
    if (quiet_) return;
    if (!now && std::chrono::duration<double>(Clock::now() - last_).count() < 0.5) return;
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

// The scenario with the flags' overrides, checked; --threads replaces the scenario's threads.
Scenario scenario_of(const RunOptions& o, toml::table& table) {
  table = parse_toml_file(o.scenario_path);
  for (const auto& assignment : o.overrides) apply_override(table, assignment);
  resolve_scenario_files(table, o.scenario_path);
  Scenario sc = load_scenario(table);
  if (o.threads) {
    if (*o.threads < 0) throw InputError("--threads", std::to_string(*o.threads), "must be >= 0 (0 = all cores)");
    sc.threads = *o.threads;
  }
  if (o.jobs < 1) throw InputError("--jobs", std::to_string(o.jobs), "must be >= 1");
  if (o.resume && o.force) throw InputError("--resume", "(with --force)", "give one of --resume and --force");
  return sc;
}

fs::path output_path(const RunOptions& o) { return o.out_dir ? fs::path(*o.out_dir) : fs::path("runs") / fs::path(o.scenario_path).stem(); }

// The output folder; one that holds results needs --resume or --force.
fs::path output_folder(const RunOptions& o) {
  const fs::path out = output_path(o);
  if (fs::exists(out) && !fs::is_empty(out) && !o.resume && !o.force) {
    throw InputError("--out", out.string(), "already holds results; give --force to start over (or another --out)");
  }
  return out;
}

// The study's folder, locked: exclusively for a whole study, shared for a Slurm array task,
// which also locks its own run folder. With --force, the folder is emptied under the lock.
std::vector<FolderLock> lock_folder(const RunOptions& o, const Scenario& sc, const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError("--out", out.string(), "cannot be created: " + ec.message());
  std::vector<FolderLock> locks;
  const bool task = o.speed_index && !o.prepare_only && !o.slurm;
  locks.emplace_back(out, task ? FolderLock::Mode::shared : FolderLock::Mode::exclusive, "--out");
  if (task) {
    const std::vector<PlannedRun> plan = plan_runs(sc);
    if (*o.speed_index >= 0 && static_cast<std::size_t>(*o.speed_index) < plan.size()) {
      const fs::path run_dir = out / plan[static_cast<std::size_t>(*o.speed_index)].dir;
      fs::create_directories(run_dir, ec);
      if (ec) throw InputError("--out", run_dir.string(), "cannot be created: " + ec.message());
      locks.emplace_back(run_dir, FolderLock::Mode::exclusive, "--speed-index");
    }
  }
  if (o.force && !o.resume) {
    for (const auto& entry : fs::directory_iterator(out)) fs::remove_all(entry.path());
  }
  return locks;
}

// --list: reads the bed's record where DIR has one, writes nothing.
void print_task_list(const RunOptions& o, const Scenario& sc) {
  const double rate = o.grain_steps_per_s.value_or(kDefaultGrainStepsPerSecond);
  if (!(rate > 0.0 && std::isfinite(rate))) throw InputError("--rate", fmt::format("{:g}", rate), "must be > 0 (grain-steps per second)");
  const std::string out = o.out_dir ? *o.out_dir : (fs::path("runs") / fs::path(o.scenario_path).stem()).string();
  std::fputs(task_list_csv(sc, task_list_bed(sc, out), rate).c_str(), stdout);
}

}  // namespace

void run_study(const RunOptions& o, Exchange* ranks) {
  if (o.virtual_ranks < 1 || o.virtual_ranks > 64) {
    throw InputError("--virtual-ranks", std::to_string(o.virtual_ranks), "must be in [1, 64]");
  }
  if (o.virtual_ranks > 1) {
    if (ranks != nullptr) throw InputError("--virtual-ranks", std::to_string(o.virtual_ranks), "is for a job of one process, not under mpirun");
    RunOptions each = o;
    each.virtual_ranks = 1;
    run_virtual_ranks(o.virtual_ranks, [&](Exchange& exchange) { run_study(each, &exchange); });
    return;
  }
  const bool writer = ranks == nullptr || ranks->is_root();
  toml::table table;
  const Scenario sc = scenario_of(o, table);
  if (o.list) {
    if (writer) print_task_list(o, sc);
    return;
  }
  if (ranks != nullptr && ranks->size() > 1 && o.slurm) {
    throw InputError("--slurm", "(over ranks)", "writes the job scripts once: run it without mpirun");
  }
  // A bed file is read and checked against the container before anything is written.
  if (!sc.preparation.bed_file.empty()) read_bed_file(sc, make_container(sc));
  // Rank 0 checks, locks and (with --force) empties the folder before any rank reads it.
  const fs::path out = writer ? output_folder(o) : output_path(o);
  const StudyFingerprints fingerprints = study_fingerprints(table, sc);
  std::vector<FolderLock> locks;
  if (writer) locks = lock_folder(o, sc, out);
  if (ranks != nullptr) ranks->wait_for_all();
  if (o.slurm) {
    write_slurm_scripts(o, sc, out);
    return;
  }
  ProgressLine line(o.quiet || !writer);
  StudyOptions options{out, o.resume, o.prepare_only, o.speed_index, o.jobs, {}, ranks};
  options.report.show = [&](const std::string& text, bool now) { line.show(text, now); };
  options.report.end_line = [&] { line.done(); };
  options.report.warn = [writer](const std::string& text) {
    if (writer) std::fprintf(stderr, "warning: %s\n", text.c_str());
  };
  // Over ranks, only rank 0's study reports itself done: the analysis and the report are its.
  if (!run_study_stages(sc, fingerprints, options)) return;
  // Array tasks that end together would otherwise write the same files at once.
  const fs::path analysis = out / "analysis";
  std::error_code ec;
  fs::create_directories(analysis, ec);
  if (ec) throw InputError("--out", analysis.string(), "cannot be created: " + ec.message());
  const FolderLock one_analysis(analysis, FolderLock::Mode::exclusive_wait, "--out");
  analyze_study(out.string());
  if (sc.analysis.report) write_report(out.string(), o.quiet);
}

}  // namespace intrude
