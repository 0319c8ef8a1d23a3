#pragma once
// A study from one scenario, the stages of `intrude run`, top to bottom (study.cpp):
//   1. resume points  every checkpoint a resume reads, read and checked before anything runs or
//                     is written;
//   2. prepare_bed    the settled bed: reused from bed.checkpoint, read from a file, rained, or
//                     poured on a lattice; writes preparation.csv, bed.json and bed.checkpoint
//                     (a stopped preparation resumes from prepare.checkpoint);
//   3. run_speed(k)   each planned run (speed and realization, protocol/realizations.hpp) from
//                     the bed as read back from bed.checkpoint: force.csv, statistics.csv, the
//                     fields and run.json (a stopped run resumes from its run.checkpoint); in
//                     waves of `jobs` runs at once;
//   4. write_summary  summary.json: the plan and the bed, once the bed is ready and after the
//                     runs (the same bytes; `analyze` finds which runs are done).
// The analysis and the report (app) follow the summary.
//
// Over ranks (StudyOptions::ranks, issue 30), every rank runs these stages alike and rank 0
// alone writes: the preparation whole on every rank (not yet split), each run's grains split
// over the ranks (Engine::decompose), which gives the one-rank run's bytes.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "io/scenario.hpp"
#include "io/scenario_fingerprint.hpp"

namespace intrude {

class Exchange;

// How a study speaks: a progress line (`now`: show it even if the last came a moment ago), the
// end of that line, and a warning.
struct StudyReporter {
  std::function<void(const std::string& text, bool now)> show;
  std::function<void()> end_line;
  std::function<void(const std::string& text)> warn;
};

struct StudyOptions {
  std::filesystem::path out;
  bool resume = false;
  bool prepare_only = false;      // stop after the bed is settled and saved
  std::optional<int> run_index;   // run only this planned run (Slurm's array index)
  int jobs = 1;                   // runs at once, each on threads / jobs threads
  StudyReporter report;
  Exchange* ranks = nullptr;      // the ranks the runs' grains are split over; null: one rank
};

// Throws InputError for a checkpoint of another scenario or a bad --speed-index (nothing run),
// RunError for a failure while running. Returns true when every planned run is done.
bool run_study_stages(const Scenario& scenario, const StudyFingerprints& fingerprints, const StudyOptions& options);

}  // namespace intrude
