#pragma once
// Helpers for the tests that run the real executable, kill it and resume it: spawning, polling
// for files, comparing result folders byte for byte (wall-clock fields aside).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace intrude_test {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void spit(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

struct Finished {
  bool killed = false;  // by the test's SIGKILL
  int exit_code = -1;
  std::string err;
};

// Starts `intrude run SCENARIO --quiet ARGS` with stderr to a file (a scenario of tests/data).
inline pid_t spawn_intrude(const std::vector<std::string>& args, const fs::path& err_file, const std::string& scenario = "tiny_run.toml") {
  std::vector<std::string> all{INTRUDE_EXECUTABLE, "run", std::string(INTRUDE_TEST_DATA_DIR) + "/" + scenario, "--quiet"};
  all.insert(all.end(), args.begin(), args.end());
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) { dup2(fd, 2); close(fd); }
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    const std::string why = std::string("cannot start ") + argv[0] + ": " + std::strerror(errno) + "\n";
    if (::write(2, why.data(), why.size()) < 0) _exit(126);
    _exit(127);
  }
  return pid;
}

// Waits for it; if `kill_when` becomes true first (polled every millisecond), sends SIGKILL.
inline Finished wait_for(pid_t pid, const fs::path& err_file, const std::function<bool()>& kill_when = {}) {
  Finished f;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, kill_when ? WNOHANG : 0);
    if (done == pid) break;
    if (kill_when && kill_when()) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      f.killed = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (WIFEXITED(status)) f.exit_code = WEXITSTATUS(status);
  f.err = slurp(err_file);
  return f;
}

inline Finished run_intrude(const std::vector<std::string>& args, const fs::path& err_file,
                            const std::function<bool()>& kill_when = {}, const std::string& scenario = "tiny_run.toml") {
  return wait_for(spawn_intrude(args, err_file, scenario), err_file, kill_when);
}

// Every file under `dir` by relative path, with bed.json's and run.json's wall times removed
// (the only wall-clock fields of a result folder), run.json's share of resting grains,
// which is of the steps of the process that wrote it, and, for a run split over ranks, how.
inline std::map<std::string, std::string> result_files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    std::string bytes = slurp(e.path());
    const std::string name = e.path().filename().string();
    if (name == "bed.json" || name == "run.json") {
      auto j = nlohmann::json::parse(bytes);
      j.erase("preparation_wall_s");
      j.erase("wall_s");
      if (j.contains("rest")) j["rest"].erase("resting_fraction");
      j.erase("own_grains_per_rank_at_start");  // a run split over ranks: how it was split
      bytes = j.dump(2);
    }
    out[rel] = std::move(bytes);
  }
  return out;
}

}  // namespace intrude_test
