#include "app/study_tasks.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <optional>
#include <string_view>

#include "app/analysis_outputs.hpp"
#include "core/error.hpp"

namespace intrude {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Where a run's bed and build are recorded: its run.json, or, for a build that predates the
// bed_checksum key, the task.json a campaign script wrote beside it.
struct Provenance {
  fs::path file;
  std::optional<std::string> commit;
  std::optional<std::string> bed_checksum;
};

bool is_hex(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
  });
}

std::optional<std::string> string_key(const json& j, const char* key, const fs::path& file) {
  if (!j.contains(key)) return std::nullopt;
  if (!j[key].is_string()) throw InputError(file.string() + " " + key, j[key].dump(), "must be a string");
  return j[key].get<std::string>();
}

std::optional<std::string> checksum_key(const json& j, const fs::path& file) {
  const std::optional<std::string> c = string_key(j, "bed_checksum", file);
  if (c && !(c->size() == 16 && is_hex(*c))) {
    throw InputError(file.string() + " bed_checksum", "\"" + *c + "\"", "must be 16 hex digits (bed.checkpoint's checksum)");
  }
  return c;
}

Provenance read_provenance(const fs::path& run_dir) {
  const fs::path run_path = run_dir / "run.json";
  const json run = read_json(run_path);
  if (!run.is_object()) throw InputError(run_path.string(), "(not an object)", "must be a run.json written by intrude run");
  Provenance p{run_path, string_key(run, "commit", run_path), checksum_key(run, run_path)};
  const fs::path task_path = run_dir / "task.json";
  if (p.bed_checksum || !fs::exists(task_path)) return p;
  const json task = read_json(task_path);
  if (!task.is_object()) throw InputError(task_path.string(), "(not an object)", "must hold \"commit\" and \"bed_checksum\"");
  Provenance t{task_path, string_key(task, "commit", task_path), checksum_key(task, task_path)};
  if (!t.commit || !t.bed_checksum) {
    throw InputError(task_path.string(), "(no commit or bed_checksum)",
                     "a task.json records both \"commit\" (a string) and \"bed_checksum\" (16 hex digits)");
  }
  return t;
}

std::string shown(const std::optional<std::string>& v) { return v ? "\"" + *v + "\"" : "(none)"; }

// The builds DIR/campaign.json allows: its commit and those shown to give the same bytes.
std::optional<std::vector<std::string>> campaign_commits(const fs::path& dir) {
  const fs::path path = dir / "campaign.json";
  if (!fs::exists(path)) return std::nullopt;
  const json c = read_json(path);
  if (!c.is_object() || !c.contains("commit") || !c["commit"].is_string()) {
    throw InputError(path.string() + " commit", c.is_object() && c.contains("commit") ? c["commit"].dump() : "(none)",
                     "must be the campaign's build, a string");
  }
  std::vector<std::string> allowed{c["commit"].get<std::string>()};
  if (!c.contains("same_bytes_as")) return allowed;
  const json& same = c["same_bytes_as"];
  if (!same.is_array() || !std::all_of(same.begin(), same.end(), [](const json& x) { return x.is_string(); })) {
    throw InputError(path.string() + " same_bytes_as", same.dump(), "must be a list of commits (strings)");
  }
  for (const json& x : same) allowed.push_back(x.get<std::string>());
  return allowed;
}

// Rule (a): every done run records the same bed.
void check_one_bed(const std::vector<Provenance>& done) {
  const auto ref = std::find_if(done.begin(), done.end(), [](const Provenance& p) { return p.bed_checksum.has_value(); });
  for (const Provenance& p : done) {
    if (!p.bed_checksum) {
      throw InputError(p.file.string() + " bed_checksum", "(none)",
                       fmt::format("must be recorded, as {} records {}: runs that name their bed cannot be combined with "
                                   "runs that do not (give the run a task.json, or run it again)",
                                   ref->file.string(), shown(ref->bed_checksum)));
    }
    if (*p.bed_checksum != *ref->bed_checksum) {
      throw InputError(p.file.string() + " bed_checksum", shown(p.bed_checksum),
                       fmt::format("must be {} as in {}: the runs of one study start from one bed", shown(ref->bed_checksum),
                                   ref->file.string()));
    }
  }
}

// Rule (b): every done run comes from the first one's build, or from one campaign.json allows.
void check_one_build(const std::vector<Provenance>& done, const std::optional<std::vector<std::string>>& campaign) {
  for (const Provenance& p : done) {
    const std::string commit = p.commit.value_or("");
    if (campaign) {
      if (std::any_of(campaign->begin(), campaign->end(), [&](const std::string& c) { return same_commit(commit, c); })) continue;
      throw InputError(p.file.string() + " commit", shown(p.commit),
                       fmt::format("must be one of \"{}\" (campaign.json's commit and same_bytes_as)", fmt::join(*campaign, "\", \"")));
    }
    if (same_commit(commit, done.front().commit.value_or(""))) continue;
    throw InputError(p.file.string() + " commit", shown(p.commit),
                     fmt::format("must be {} as in {}: the runs of one study come from one build (campaign.json's "
                                 "same_bytes_as can name builds shown to give the same bytes)",
                                 shown(done.front().commit), done.front().file.string()));
  }
}

}  // namespace

std::vector<int> StudyTasks::missing() const {
  std::vector<int> k;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (!tasks[i].done) k.push_back(static_cast<int>(i));
  }
  return k;
}

bool StudyTasks::all_done() const {
  return std::all_of(tasks.begin(), tasks.end(), [](const StudyTask& t) { return t.done; });
}

bool StudyTasks::speed_done(double v0_m_s) const {
  return std::all_of(tasks.begin(), tasks.end(), [&](const StudyTask& t) { return t.v0_m_s != v0_m_s || t.done; });
}

std::vector<double> StudyTasks::pending_speeds() const {
  std::vector<double> v;
  for (const StudyTask& t : tasks) {
    if (!t.done && std::find(v.begin(), v.end(), t.v0_m_s) == v.end()) v.push_back(t.v0_m_s);
  }
  std::sort(v.begin(), v.end());
  return v;
}

bool StudyTasks::statistics_pending() const {
  return std::any_of(tasks.begin(), tasks.end(), [](const StudyTask& t) { return !t.done && t.has_statistics; });
}

StudyTasks read_study_tasks(const fs::path& dir, const json& runs) {
  const fs::path summary_path = dir / "summary.json";
  StudyTasks out;
  for (const json& run : runs) {
    if (!run.is_object() || !run.contains("force_csv") || !run["force_csv"].is_string()) {
      throw InputError(summary_path.string(), "(a run without force_csv)", "every run must name its force.csv");
    }
    StudyTask t;
    t.v0_m_s = json_number(run, "v0_m_s", summary_path);
    if (run.contains("realization") && run["realization"].is_number_integer()) t.realization = run["realization"].get<int>();
    const std::string force_csv = run["force_csv"].get<std::string>();
    t.dir = run.contains("dir") && run["dir"].is_string() ? run["dir"].get<std::string>() : fs::path(force_csv).parent_path().string();
    t.done = fs::exists(dir / t.dir / "run.json") && fs::exists(dir / force_csv);
    t.has_statistics = run.contains("statistics_csv");
    out.tasks.push_back(t);
  }
  return out;
}

void check_one_bed_and_build(const fs::path& dir, const StudyTasks& tasks) {
  std::vector<Provenance> done;
  for (const StudyTask& t : tasks.tasks) {
    if (t.done) done.push_back(read_provenance(dir / t.dir));
  }
  const std::optional<std::vector<std::string>> campaign = campaign_commits(dir);
  if (done.empty()) return;
  // A folder from before the bed checksum (no run records one, no campaign.json) was written
  // by `intrude run` alone, every run from the folder's one bed.checkpoint, before builds
  // promised anything by their commit: neither rule applies to it.
  const bool records_beds = std::any_of(done.begin(), done.end(), [](const Provenance& p) { return p.bed_checksum.has_value(); });
  if (records_beds) check_one_bed(done);
  if (records_beds || campaign) check_one_build(done, campaign);
}

bool same_commit(const std::string& a, const std::string& b) {
  constexpr std::string_view dirty = "-dirty";
  const bool a_dirty = a.ends_with(dirty), b_dirty = b.ends_with(dirty);
  if (a_dirty != b_dirty) return false;
  const std::string_view x = std::string_view(a).substr(0, a.size() - (a_dirty ? dirty.size() : 0));
  const std::string_view y = std::string_view(b).substr(0, b.size() - (b_dirty ? dirty.size() : 0));
  if (x == y) return true;
  const std::size_t n = std::min(x.size(), y.size());
  return n >= 7 && is_hex(x) && is_hex(y) && x.substr(0, n) == y.substr(0, n);
}

}  // namespace intrude
