#pragma once
// The interrupted run that the intruder tests share: the bed alone, then the run stopped by a
// NaN injected `nan_after_steps` steps after the bed (exit 1, a run checkpoint left), then
// resumed to its end. The resumed run's files must be the uninterrupted run's bytes.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

#include "run_executable.hpp"

namespace intrude::test {

inline std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `args`: the run's command line with --resume and --out CUT, ending in a space. `run`: the
// run's folder name in CUT and WHOLE; `files`: what must match there.
inline void expect_resumed_bytes(const std::string& args, std::uint64_t bed_step, std::uint64_t nan_after_steps,
                                 const std::filesystem::path& cut, const std::filesystem::path& whole, const std::string& run,
                                 std::initializer_list<const char*> files = {"force.csv"}) {
  Outcome o = run_intrude(args + "--prepare-only");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  o = run_intrude(args + "--set run.inject_nan_at_step=" + std::to_string(bed_step + nan_after_steps));
  ASSERT_EQ(o.exit_code, 1) << o.err;
  ASSERT_TRUE(std::filesystem::exists(cut / run / "run.checkpoint")) << o.err;
  o = run_intrude(args);
  ASSERT_EQ(o.exit_code, 0) << o.err;
  for (const char* f : files) EXPECT_EQ(file_bytes(cut / run / f), file_bytes(whole / run / f)) << f;
}

}  // namespace intrude::test
