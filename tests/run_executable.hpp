#pragma once
// Runs the intrude executable under test with a shell command line and returns its exit code
// (128 + signal when killed) and what it printed.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace intrude::test {

struct Outcome {
  int exit_code;
  std::string out, err;
};

inline Outcome run_intrude(const std::string& args) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string out_path = (dir / ("intrude_test_out_" + std::to_string(::getpid()))).string();
  const std::string err_path = out_path + ".err";
  const int status = std::system((std::string(INTRUDE_EXECUTABLE) + " " + args + " >" + out_path + " 2>" + err_path).c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  Outcome o{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(out_path), slurp(err_path)};
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return o;
}

}  // namespace intrude::test
