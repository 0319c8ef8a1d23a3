#include "app/report_command.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"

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
