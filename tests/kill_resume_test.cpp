// Exact continuation (issue 5): tiny_run killed with SIGKILL at three moments (in the
// preparation, in the first speed, in the second), resumed each time, ends with the same bytes
// as a run never interrupted (and never checkpointed); damaged checkpoints are detected and
// either replaced by the previous one or refused with exit code 2, leaving the folder as it was.
#include <gtest/gtest.h>

#include "contact/hertz_history.hpp"
#include "io/bed_checkpoint.hpp"
#include "kill_test_support.hpp"

namespace {

using namespace intrude_test;

const std::vector<std::string> kFrequent{"--set", "run.checkpoint_interval=0.001"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void expect_same_results(const fs::path& expected, const fs::path& actual) {
  const auto a = result_files(expected), b = result_files(actual);
  std::vector<std::string> names_a, names_b;
  for (const auto& [k, v] : a) names_a.push_back(k);
  for (const auto& [k, v] : b) names_b.push_back(k);
  ASSERT_EQ(names_a, names_b);
  for (const auto& [name, bytes] : a) EXPECT_TRUE(bytes == b.at(name)) << name << " differs";
}

void kill_three_times_and_resume(const std::vector<std::string>& sets, const std::string& tag) {
  const fs::path root = fs::temp_directory_path() / ("intrude_kill_" + tag + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path whole = root / "whole", cut = root / "cut", err = root / "err.txt";
  // The reference, alongside (686 grains run on one thread anyway): no checkpoints at all.
  const pid_t reference = spawn_intrude(with({"--out", whole.string(), "--set", "run.checkpoint_wall_interval=0"}, sets), root / "whole.err");

  const auto args = with(with({"--out", cut.string()}, kFrequent), sets);
  const auto resume = with(args, {"--resume"});
  // 1: in the preparation, once two checkpoints exist.
  Finished f = run_intrude(args, err, [&] { return fs::exists(cut / "prepare.checkpoint.previous"); });
  ASSERT_TRUE(f.killed) << f.err;
  ASSERT_FALSE(fs::exists(cut / "bed.checkpoint"));
  // 2: in the first speed's intrusion.
  f = run_intrude(resume, err, [&] { return fs::exists(cut / "v1.000" / "run.checkpoint"); });
  ASSERT_TRUE(f.killed) << f.err;
  ASSERT_FALSE(fs::exists(cut / "v1.000" / "run.json"));
  // 3: in the second.
  f = run_intrude(resume, err, [&] { return fs::exists(cut / "v2.000" / "run.checkpoint"); });
  ASSERT_TRUE(f.killed) << f.err;
  ASSERT_FALSE(fs::exists(cut / "v2.000" / "run.json"));
  f = run_intrude(resume, err);
  ASSERT_EQ(f.exit_code, 0) << f.err;
  f = wait_for(reference, root / "whole.err");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  // Every file, checkpoints of finished stages removed, the rest byte for byte.
  expect_same_results(whole, cut);
  fs::remove_all(root);
}

TEST(KillResume, ThreeKillsAndResumesGiveTheBytesOfAnUninterruptedRun) { kill_three_times_and_resume({}, ""); }

// Resting grains in the rain and in the intrusion (engine/rest_zones.hpp), with 2 mm cubes so
// that part of tiny_run's 2 cm box rests: their classification comes back with the state.
TEST(KillResume, WithRestingGrainsTheBytesOfAnUninterruptedRunToo) {
  kill_three_times_and_resume({"--set", "preparation.rest_speed=0.05", "--set", "run.rest_speed=0.05", "--set", "run.rest_buffer=0.0022"},
                              "rest_");
}

// A speed stopped part way (by a NaN injected after a few checkpoints; the injection is not part
// of the fingerprint, so the folder resumes without it) is the starting point of each case.
class DamagedCheckpoint : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("intrude_damage_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    bed_ = root_ / "bed";
    ASSERT_EQ(run_intrude({"--out", bed_.string(), "--prepare-only"}, root_ / "err").exit_code, 0);
    const auto bed = intrude::read_bed_checkpoint<intrude::HertzHistoryLaw::History>((bed_ / "bed.checkpoint").string());
    // Two and a half chunks into the first speed: checkpoints after the first and second.
    const std::string nan_at = "run.inject_nan_at_step=" + std::to_string(bed.step + 2500);
    for (auto [dir, extra] : {std::pair{&stopped_, std::string("intruder.max_depth=0.004")},
                              std::pair{&foreign_, std::string("intruder.max_depth=0.0035")}}) {
      *dir = root_ / (dir == &stopped_ ? "stopped" : "foreign");
      fs::copy(bed_, *dir, fs::copy_options::recursive);
      const Finished f = run_intrude(with({"--out", dir->string(), "--resume", "--set", nan_at, "--set", extra}, kFrequent),
                                     root_ / "err");
      ASSERT_EQ(f.exit_code, 1) << f.err;
      ASSERT_TRUE(fs::exists(*dir / "v1.000" / "run.checkpoint.previous"));
    }
    reference_ = root_ / "reference";
    fs::copy(stopped_, reference_, fs::copy_options::recursive);
    const Finished f = run_intrude({"--out", reference_.string(), "--resume"}, root_ / "err");
    ASSERT_EQ(f.exit_code, 0) << f.err;
    ASSERT_TRUE(f.err.empty()) << f.err;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  // A copy of the stopped folder, damaged by `damage`, resumed.
  Finished resume_damaged(const std::string& name, const std::function<void(const fs::path&)>& damage,
                          std::map<std::string, std::string>* before = nullptr) {
    const fs::path dir = root_ / name;
    fs::copy(stopped_, dir, fs::copy_options::recursive);
    damage(dir / "v1.000");
    if (before) *before = result_files(dir);
    return run_intrude({"--out", dir.string(), "--resume"}, root_ / (name + ".err"));
  }

  static fs::path root_, bed_, stopped_, foreign_, reference_;
};

fs::path DamagedCheckpoint::root_, DamagedCheckpoint::bed_, DamagedCheckpoint::stopped_, DamagedCheckpoint::foreign_,
    DamagedCheckpoint::reference_;

void flip_byte(const fs::path& p, std::size_t at) {
  std::string b = slurp(p);
  b[at] = static_cast<char>(b[at] ^ 0x20);
  spit(p, b);
}

void truncate_half(const fs::path& p) {
  const std::string b = slurp(p);
  spit(p, b.substr(0, b.size() / 2));
}

std::uint64_t fnv1a(const std::string& b) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : b) { h ^= c; h *= 1099511628211ULL; }
  return h;
}

TEST_F(DamagedCheckpoint, StoppedRunResumedFromItsLastGoodCheckpointMatchesAFreshResume) {
  // The reference resumed the NaN-stopped folder; a second folder stopped the same way gives
  // the same bytes (and the injection left nothing behind that differs).
  const Finished f = resume_damaged("undamaged", [](const fs::path&) {});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  expect_same_results(reference_, root_ / "undamaged");
}

TEST_F(DamagedCheckpoint, FlippedByteFallsBackToThePreviousCheckpoint) {
  const Finished f = resume_damaged("flipped", [](const fs::path& v) { flip_byte(v / "run.checkpoint", 5000); });
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_NE(f.err.find("run.checkpoint"), std::string::npos) << f.err;
  EXPECT_NE(f.err.find("checksum"), std::string::npos) << f.err;
  EXPECT_NE(f.err.find("resuming from"), std::string::npos) << f.err;
  expect_same_results(reference_, root_ / "flipped");
}

TEST_F(DamagedCheckpoint, AnotherScenariosCheckpointFallsBackThenIsRefused) {
  Finished f = resume_damaged("swapped_one", [](const fs::path& v) {
    fs::copy_file(foreign_ / "v1.000" / "run.checkpoint", v / "run.checkpoint", fs::copy_options::overwrite_existing);
  });
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_NE(f.err.find("different scenario"), std::string::npos) << f.err;
  expect_same_results(reference_, root_ / "swapped_one");

  std::map<std::string, std::string> before;
  f = resume_damaged("swapped_both", [](const fs::path& v) {
    for (const char* name : {"run.checkpoint", "run.checkpoint.previous"}) {
      fs::copy_file(foreign_ / "v1.000" / name, v / name, fs::copy_options::overwrite_existing);
    }
  }, &before);
  EXPECT_EQ(f.exit_code, 2) << f.err;
  EXPECT_NE(f.err.find("different scenario"), std::string::npos) << f.err;
  EXPECT_EQ(result_files(root_ / "swapped_both"), before) << "a refused resume changed the folder";
}

TEST_F(DamagedCheckpoint, TruncatedOrOtherVersionWithoutAGoodPreviousExitsTwoNamingTheFile) {
  std::map<std::string, std::string> before;
  Finished f = resume_damaged("truncated_both", [](const fs::path& v) {
    truncate_half(v / "run.checkpoint");
    truncate_half(v / "run.checkpoint.previous");
  }, &before);
  EXPECT_EQ(f.exit_code, 2) << f.err;
  EXPECT_NE(f.err.find("v1.000/run.checkpoint"), std::string::npos) << f.err;
  EXPECT_NE(f.err.find("checksum"), std::string::npos) << f.err;
  EXPECT_NE(f.err.find("run.checkpoint.previous is not usable either"), std::string::npos) << f.err;
  EXPECT_EQ(std::count(f.err.begin(), f.err.end(), '\n'), 1) << f.err;
  EXPECT_EQ(result_files(root_ / "truncated_both"), before);

  f = resume_damaged("other_version", [](const fs::path& v) {
    fs::remove(v / "run.checkpoint.previous");
    std::string b = slurp(v / "run.checkpoint");
    b[12] = 7;  // the format version, after the 12-byte magic; resealed so only the version is wrong
    const std::uint64_t sum = fnv1a(b.substr(0, b.size() - 8));
    std::memcpy(b.data() + b.size() - 8, &sum, 8);
    spit(v / "run.checkpoint", b);
  }, &before);
  EXPECT_EQ(f.exit_code, 2) << f.err;
  EXPECT_NE(f.err.find("another format version"), std::string::npos) << f.err;
  EXPECT_EQ(result_files(root_ / "other_version"), before);

  f = resume_damaged("truncated_by_one", [](const fs::path& v) {
    fs::remove(v / "run.checkpoint.previous");
    const std::string b = slurp(v / "run.checkpoint");
    spit(v / "run.checkpoint", b.substr(0, b.size() - 1));
  });
  EXPECT_EQ(f.exit_code, 2) << f.err;
  EXPECT_NE(f.err.find("run.checkpoint"), std::string::npos) << f.err;
}

}  // namespace
