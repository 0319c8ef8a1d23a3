// `intrude run` over ranks (issue 30, docs/mpi-design.md stage 2): the hidden --virtual-ranks N
// runs every rank as a thread of one process through the same Exchange as mpirun's ranks. Each
// run's grains are split over the ranks (the preparation runs whole on every rank, rank 0 alone
// writes), and every output file has the bytes of the one-rank, one-thread run: the constant
// speed, free flight, constant force and a plate on a path, and a run killed three times and
// resumed on another rank count each time.
#include <gtest/gtest.h>

#include <numeric>

#include "kill_test_support.hpp"

namespace {

using namespace intrude_test;

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<std::string> ranks(int n) { return {"--virtual-ranks", std::to_string(n)}; }

void expect_same_results(const fs::path& expected, const fs::path& actual) {
  const auto a = result_files(expected), b = result_files(actual);
  std::vector<std::string> names_a, names_b;
  for (const auto& [k, v] : a) names_a.push_back(k);
  for (const auto& [k, v] : b) names_b.push_back(k);
  ASSERT_EQ(names_a, names_b) << actual;
  for (const auto& [name, bytes] : a) EXPECT_TRUE(bytes == b.at(name)) << actual / name << " differs";
}

// The split is real: every rank owned grains of the run, and together all of them.
void expect_split(const fs::path& run_json, int n_ranks) {
  const auto j = nlohmann::json::parse(slurp(run_json));
  ASSERT_TRUE(j.contains("own_grains_per_rank_at_start")) << run_json;
  const std::vector<std::uint64_t> own = j["own_grains_per_rank_at_start"];
  ASSERT_EQ(own.size(), static_cast<std::size_t>(n_ranks));
  for (std::uint64_t n : own) EXPECT_GT(n, 0u) << run_json;
  EXPECT_EQ(std::accumulate(own.begin(), own.end(), std::uint64_t{0}), j["n_grains"].get<std::uint64_t>());
}

class RankedRun : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("intrude_ranked_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  // One rank's and `n` ranks' runs of the same arguments, compared file by file.
  void compare(const std::string& tag, const std::vector<std::string>& sets, const std::vector<std::pair<int, int>>& ranks_threads,
               const std::string& run_dir, const std::string& scenario = "tiny_run.toml") {
    const fs::path one = root_ / (tag + "_1");
    const Finished f = run_intrude(with({"--out", one.string(), "--threads", "1"}, sets), root_ / "err", {}, scenario);
    ASSERT_EQ(f.exit_code, 0) << f.err;
    for (const auto& [n, threads] : ranks_threads) {
      const fs::path many = root_ / (tag + "_" + std::to_string(n) + "x" + std::to_string(threads));
      const Finished g =
          run_intrude(with(with({"--out", many.string(), "--threads", std::to_string(threads)}, sets), ranks(n)), root_ / "err", {}, scenario);
      ASSERT_EQ(g.exit_code, 0) << g.err;
      expect_split(many / run_dir / "run.json", n);
      expect_same_results(one, many);
    }
  }
  fs::path root_;
};

TEST_F(RankedRun, OneToFourRanksAndTwoByTwoWriteTheOneRankBytes) {
  compare("speed", {}, {{2, 1}, {3, 1}, {4, 1}, {2, 2}}, "v2.000");
}

// The same rank count cut three ways (run.rank_grid): 4 columns along x, 4 along y, 2 x 2.
TEST_F(RankedRun, FourRanksCutThreeWaysWriteTheOneRankBytes) {
  for (const char* grid : {"[4, 1]", "[1, 4]", "[2, 2]"}) {
    SCOPED_TRACE(grid);
    compare(std::string("grid") + grid[1] + grid[4], {"--set", std::string("run.rank_grid=") + grid}, {{4, 1}}, "v2.000");
  }
}

// Re-cut at every list build by grains and contacts (run.rank_balance = "load").
TEST_F(RankedRun, ReCutByLoadAtEveryBuildWritesTheOneRankBytes) {
  compare("balanced", {"--set", "run.rank_balance=\"load\""}, {{3, 1}}, "v2.000");
}

TEST_F(RankedRun, FreeFlightConstantForceAndAPathWriteTheOneRankBytes) {
  compare("free", {"--set", "intruder.mode=\"free-flight\"", "--set", "intruder.mass=0.002", "--set", "intruder.speeds=[0.6]", "--set",
                   "intruder.max_depth=0.0055"},
          {{3, 1}}, "v0.600");
  compare("force", {"--set", "intruder.mode=\"constant-force\"", "--set", "intruder.mass=0.002", "--set", "intruder.forces=[0.05]",
                    "--set", "intruder.max_depth=0.0055"},
          {{3, 1}}, "f0.050");
  // tiny_path.toml: a plate pushed down, then dragged while it turns, with its stress map (the
  // recorded contacts gathered over the ranks).
  compare("path", {}, {{2, 1}}, "path", "tiny_path.toml");
}

// Killed in the preparation on 3 ranks, in the first speed on 2, in the second on 4, and
// finished on 1: the bytes of a run never interrupted, on one rank.
TEST_F(RankedRun, KilledAndResumedOnOtherRankCountsGivesTheUninterruptedBytes) {
  const fs::path whole = root_ / "whole", cut = root_ / "cut", err = root_ / "err.txt";
  Finished f = run_intrude({"--out", whole.string(), "--threads", "1", "--set", "run.checkpoint_wall_interval=0"}, root_ / "whole.err");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const std::vector<std::string> args{"--out", cut.string(), "--threads", "1", "--set", "run.checkpoint_interval=0.001"};
  const auto resume = with(args, {"--resume"});
  f = run_intrude(with(args, ranks(3)), err, [&] { return fs::exists(cut / "prepare.checkpoint.previous"); });
  ASSERT_TRUE(f.killed) << f.err;
  ASSERT_FALSE(fs::exists(cut / "bed.checkpoint"));
  f = run_intrude(with(resume, ranks(2)), err, [&] { return fs::exists(cut / "v1.000" / "run.checkpoint.previous"); });
  ASSERT_TRUE(f.killed) << f.err;
  ASSERT_FALSE(fs::exists(cut / "v1.000" / "run.json"));
  f = run_intrude(with(resume, ranks(4)), err, [&] { return fs::exists(cut / "v2.000" / "run.checkpoint.previous"); });
  ASSERT_TRUE(f.killed) << f.err;
  ASSERT_FALSE(fs::exists(cut / "v2.000" / "run.json"));
  f = run_intrude(resume, err);
  ASSERT_EQ(f.exit_code, 0) << f.err;
  expect_same_results(whole, cut);
}

// A grain turned NaN on purpose stops every rank with the one-rank run's line and exit code.
TEST_F(RankedRun, ANonFiniteGrainStopsEveryRankWithTheOneRankMessage) {
  const fs::path bed = root_ / "bed";
  Finished f = run_intrude({"--out", bed.string(), "--threads", "1", "--prepare-only"}, root_ / "err");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  std::string one_rank_err;
  for (int n : {1, 3}) {
    const fs::path dir = root_ / ("nan_" + std::to_string(n));
    fs::create_directories(dir);
    for (const char* name : {"bed.checkpoint", "bed.json"}) fs::copy_file(bed / name, dir / name);
    f = run_intrude(with({"--out", dir.string(), "--resume", "--threads", "1", "--set", "run.inject_nan_at_step=2000"}, ranks(n)),
                    root_ / "err");
    EXPECT_EQ(f.exit_code, 1) << f.err;
    EXPECT_NE(f.err.find("unstable at step 2001 "), std::string::npos) << f.err;
    if (n == 1) one_rank_err = f.err;
    EXPECT_EQ(f.err, one_rank_err);
  }
}

TEST_F(RankedRun, WhatIsNotSplitYetIsRefusedWithTheKey) {
  const fs::path dir = root_ / "refused";
  for (const auto& [sets, key] : {std::pair{with({"--set", "run.rest_speed=0.05"}, ranks(2)), std::string("run.rest_speed")},
                                  std::pair{with({"--jobs", "2"}, ranks(2)), std::string("--jobs")},
                                  std::pair{ranks(0), std::string("--virtual-ranks")},
                                  std::pair{with({"--set", "run.rank_grid=[2, 2]"}, ranks(2)), std::string("run.rank_grid")},
                                  std::pair{with({"--set", "run.rank_grid=[1, 2.5]"}, ranks(2)), std::string("run.rank_grid")},
                                  std::pair{with({"--set", "run.rank_grid=[9, 1]"}, ranks(9)), std::string("rank grid")},
                                  std::pair{with({"--set", "run.rank_balance=\"grains\""}, ranks(2)), std::string("run.rank_balance")}}) {
    const Finished f = run_intrude(with({"--out", dir.string(), "--force"}, sets), root_ / "err");
    EXPECT_EQ(f.exit_code, 2) << f.err;
    EXPECT_NE(f.err.find(key), std::string::npos) << f.err;
  }
}

}  // namespace
