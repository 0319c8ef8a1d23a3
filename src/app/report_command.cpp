#include "app/report_command.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/predict_command.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"

#ifndef INTRUDE_REPORT_SCRIPT
#define INTRUDE_REPORT_SCRIPT "report/intrude_report.py"
#endif

namespace intrude {

namespace {

// The report script: INTRUDE_REPORT_SCRIPT if set; else the installed one beside the program
// (<prefix>/bin/intrude and <prefix>/share/intrude/report/); else the source tree's.
std::string report_script() {
  if (const char* v = std::getenv("INTRUDE_REPORT_SCRIPT"); v && *v) return v;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share" / "intrude" / "report" / "intrude_report.py";
    if (std::filesystem::exists(installed, ec)) return installed.string();
  }
  return INTRUDE_REPORT_SCRIPT;
}

std::string from_env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : std::string(fallback);
}

// With DIR/model.json (intrude fit), the model's curve for every speed of the study, at the
// study's rod diameter and gravity, into DIR/analysis/predictions.csv for the report to draw.
void write_predictions(const std::filesystem::path& dir) {
  const std::filesystem::path model = dir / "model.json";
  if (!std::filesystem::exists(model)) return;
  std::ifstream in(dir / "analysis" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
  if (s.is_discarded() || !s.contains("speeds") || !s.contains("inputs")) return;
  std::string csv = "v0_m_s,depth_m,time_s,force_z_N,force_low_N,force_high_N\n";
  for (const nlohmann::json& sp : s["speeds"]) {
    // A pending speed (a partial study) has no depth reached yet to draw the model down to.
    if (sp.contains("max_t_tilde") && !sp["max_t_tilde"].is_number()) continue;
    PredictOptions o;
    o.model_path = model.string();
    o.speed_m_s = sp.value("v0_m_s", 0.0);
    o.diameter_m = s["inputs"].value("diameter_m", 0.02);
    o.gravity_m_s2 = s["inputs"].value("gravity_m_s2", 9.81);
    o.max_depth_m = std::max(sp.value("max_t_tilde", 0.0) * o.speed_m_s * std::sqrt(*o.diameter_m / *o.gravity_m_s2), 1e-3);
    o.band = true;
    std::istringstream rows(prediction_csv(o, false));
    std::string line;
    std::getline(rows, line);  // the header
    while (std::getline(rows, line)) csv += fmt::format("{:g},{}\n", o.speed_m_s, line);
  }
  write_file_atomically((dir / "analysis" / "predictions.csv").string(), csv);
}

}  // namespace

void write_report(const std::string& dir, bool quiet) {
  const std::string python = from_env("INTRUDE_PYTHON", "/usr/bin/python3");
  const std::string script = report_script();
  if (!std::filesystem::exists(script)) {
    throw RunError("the report script " + script + " is missing (set INTRUDE_REPORT_SCRIPT to its path)");
  }
  if (!std::filesystem::exists(std::filesystem::path(dir) / "analysis" / "summary.json")) {
    throw InputError((std::filesystem::path(dir) / "analysis" / "summary.json").string(), "(missing)",
                     "run intrude analyze DIR first");
  }
  write_predictions(dir);
  const pid_t pid = fork();
  if (pid < 0) throw RunError("cannot start " + python);
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(python.c_str()), const_cast<char*>(script.c_str()), const_cast<char*>(dir.c_str()),
                            nullptr};
    if (quiet) {
      // Keep stderr for errors; the script prints only the index path on stdout.
      if (std::freopen("/dev/null", "w", stdout) == nullptr) _exit(127);
    }
    execv(python.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) throw RunError("lost the report process");
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2) {
    throw InputError(dir, "(analysis files)", "the report could not read them (see the line above)");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    throw RunError("cannot run " + python + " (install python3-matplotlib and python3-numpy, or set INTRUDE_PYTHON)");
  }
  throw RunError("the report script failed (" + script + ")");
}

}  // namespace intrude
