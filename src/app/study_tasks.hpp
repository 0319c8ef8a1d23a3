#pragma once
// The tasks of a study folder (summary.json's "runs", index K in plan order, the K of
// `intrude run --speed-index K`), which of them are done, and the check that the done ones
// come from one bed and one build before `intrude analyze` combines them
// (docs/analysis-files.md, "Partial studies" and "Mixing").
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace intrude {

struct StudyTask {
  double v0_m_s = 0.0;
  int realization = 0;
  std::string dir;                  // relative to the study folder
  bool done = false;                // DIR/<dir>/run.json and its force.csv both exist
  bool has_statistics = false;      // the run lists a statistics.csv
};

struct StudyTasks {
  std::vector<StudyTask> tasks;     // in the order of summary.json's "runs"

  std::vector<int> missing() const;
  bool all_done() const;
  // Every realization of this speed is done.
  bool speed_done(double v0_m_s) const;
  // The speeds with a realization still missing, ascending.
  std::vector<double> pending_speeds() const;
  // A run that lists statistics is missing: the numbers pooled over all runs' statistics wait.
  bool statistics_pending() const;
};

// InputError naming summary.json for a run without v0_m_s or force_csv.
StudyTasks read_study_tasks(const std::filesystem::path& dir, const nlohmann::json& runs);

// InputError naming the first done run whose bed checksum or commit cannot be combined with
// the others' (docs/analysis-files.md, "Mixing"); nothing is written either way.
void check_one_bed_and_build(const std::filesystem::path& dir, const StudyTasks& tasks);

// Two commits as builds record them (git describe --abbrev=12, "-dirty" when the checkout
// had changes): the same when neither or both are dirty and one is a prefix of the other
// (at least 7 hex digits), or when they are equal.
bool same_commit(const std::string& a, const std::string& b);

}  // namespace intrude
