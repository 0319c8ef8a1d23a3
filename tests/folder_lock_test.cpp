// One writer per result folder (io/folder_lock.hpp), with real processes: a second study on a
// folder in use is refused at once (exit 2, naming the folder and the process that holds it)
// and the first finishes whole; two Slurm-style tasks of one study, on different runs, go side
// by side, while a second task on the same run is refused.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "run_executable.hpp"

namespace {

namespace fs = std::filesystem;

std::string tiny() { return std::string(INTRUDE_TEST_DATA_DIR) + "/tiny_run.toml"; }

// Starts intrude in the background; returns its pid.
pid_t start(const std::string& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string command = std::string("exec ") + INTRUDE_EXECUTABLE + " " + args + " >" + log.string() + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Until `file` exists (the first process is well into its work), at most 30 s.
void await(const fs::path& file) {
  for (int i = 0; i < 3000 && !fs::exists(file); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(FolderLock, ASecondStudyOnAFolderInUseIsRefused) {
  const fs::path dir = fs::temp_directory_path() / ("intrude_lock_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const pid_t first = start("run " + tiny() + " --quiet --out " + dir.string() + " --set run.checkpoint_interval=0.001", dir.string() + ".log");
  await(dir / "prepare.checkpoint");
  const auto second = intrude::test::run_intrude("run " + tiny() + " --quiet --force --out " + dir.string());
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_NE(second.err.find("--out"), std::string::npos) << second.err;
  EXPECT_NE(second.err.find(dir.string()), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("is in use by intrude (process " + std::to_string(first)), std::string::npos) << second.err;
  EXPECT_EQ(wait_for(first), 0) << slurp(dir.string() + ".log");
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  // Released at exit: the next study in the folder goes ahead.
  EXPECT_EQ(intrude::test::run_intrude("run " + tiny() + " --quiet --resume --out " + dir.string()).exit_code, 0);
  fs::remove_all(dir);
  fs::remove(dir.string() + ".log");
}

TEST(FolderLock, ArrayTasksOfOneStudyShareTheFolderButNotARun) {
  const fs::path dir = fs::temp_directory_path() / ("intrude_lock_tasks_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ASSERT_EQ(intrude::test::run_intrude("run " + tiny() + " --quiet --prepare-only --out " + dir.string()).exit_code, 0);
  const std::string task = "run " + tiny() + " --quiet --resume --out " + dir.string() + " --speed-index ";
  const pid_t a = start(task + "0 --set run.checkpoint_interval=0.0002", dir.string() + ".a");
  await(dir / "v1.000" / "run.checkpoint");
  const pid_t b = start(task + "1", dir.string() + ".b");
  const auto same = intrude::test::run_intrude(task + "0");
  EXPECT_EQ(same.exit_code, 2) << same.err;
  EXPECT_NE(same.err.find("--speed-index"), std::string::npos) << same.err;
  EXPECT_EQ(wait_for(a), 0) << slurp(dir.string() + ".a");
  EXPECT_EQ(wait_for(b), 0) << slurp(dir.string() + ".b");
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  fs::remove_all(dir);
  for (const char* s : {".a", ".b"}) fs::remove(dir.string() + s);
}

}  // namespace
