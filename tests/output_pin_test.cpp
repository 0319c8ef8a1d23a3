// A REGRESSION GUARD, not a physics test: the bytes of a small study's outputs for both contact
// laws, pinned when the architecture work of issue 22 began, so that a restructuring that
// changes a trajectory or an output by a single bit fails here. The expected hashes were taken
// from intrude's own output; a deliberate change of an output updates them, and says why in
// its commit. Re-pinned for issue 20 (force.csv's speed_m_s column, summary.json's mode) and
// -ffp-contract=off (the bits no longer follow the CPU that -march=native tunes for), and the
// analysis hashes alone for issue 27 (analysis/summary.json gains "missing_tasks": []; without
// that line its bytes are the earlier pin's), and force.csv's for issue 29 (the reference
// point's position, x_m, y_m, z_m, as the last columns, and then its velocity, angular velocity
// and orientation, ten more): without those thirteen columns its bytes are the earlier pin's
// (force_1_before, force_2_before), so no trajectory moved. Re-pinned on 2026-12-22 for the
// torque columns' names (torque_x_Nm, as CONTRACTS.md has them): the header alone changed, and
// the earlier names put back give the earlier hashes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "io/byte_codec.hpp"
#include "run_executable.hpp"

namespace {

namespace fs = std::filesystem;

std::string hash_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  // The build's provenance (version and commit, issue 21) is the one part that changes from
  // commit to commit by design; the pin holds for everything else, as written before it.
  for (const char* key : {"version", "commit"}) {
    const std::string line_start = std::string(",\n  \"") + key + "\": \"";
    const auto at = bytes.find(line_start);
    if (at != std::string::npos) bytes.erase(at, bytes.find('"', at + line_start.size()) + 1 - at);
  }
  return bytes.empty() ? "(missing)" : std::to_string(intrude::fnv1a(bytes.data(), bytes.size()));
}

// force.csv without its last thirteen columns (issue 29's x_m, y_m, z_m, then the velocity,
// angular velocity and orientation quaternion of the path mode).
std::string hash_without_position(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string line, kept;
  bool header = true;
  while (std::getline(in, line)) {
    for (int k = 0; k < 13; ++k) line.erase(line.rfind(','));
    // The torque columns' names as they were when the old hashes were taken (torque_x_N_m,
    // renamed torque_x_Nm on 2026-12-22 as CONTRACTS.md names them).
    for (std::size_t at; header && (at = line.find("_Nm")) != std::string::npos;) line.replace(at, 3, "_N_m");
    header = false;
    kept += line + "\n";
  }
  return kept.empty() ? "(missing)" : std::to_string(intrude::fnv1a(kept.data(), kept.size()));
}

struct Pinned {
  const char* name;
  const char* sets;
  const char* force_1, *force_2, *summary, *analysis;
  const char* force_1_before, *force_2_before;  // without the position columns
};

class OutputPin : public ::testing::TestWithParam<Pinned> {};

TEST_P(OutputPin, SmallStudyWritesThePinnedBytes) {
  const Pinned& p = GetParam();
  const fs::path dir = fs::temp_directory_path() / (std::string("intrude_pin_") + p.name);
  const auto o = intrude::test::run_intrude(std::string("run ") + INTRUDE_TEST_DATA_DIR + "/tiny_run.toml --quiet --force --out " +
                                            dir.string() + " " + p.sets);
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(hash_of(dir / "v1.000" / "force.csv"), p.force_1);
  EXPECT_EQ(hash_of(dir / "v2.000" / "force.csv"), p.force_2);
  EXPECT_EQ(hash_without_position(dir / "v1.000" / "force.csv"), p.force_1_before);
  EXPECT_EQ(hash_without_position(dir / "v2.000" / "force.csv"), p.force_2_before);
  EXPECT_EQ(hash_of(dir / "summary.json"), p.summary);
  EXPECT_EQ(hash_of(dir / "analysis" / "summary.json"), p.analysis);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Laws, OutputPin,
    ::testing::Values(Pinned{"hertz_history", "", "1210321017372029830", "8339963666291950731", "15037409670358651383",
                             "12815597632909299647", "7053633756634606014", "5117854103443534144"},
                      Pinned{"hertz_mindlin",
                             "--set 'contact.law=\"hertz-mindlin\"' --set contact.young_modulus=1.4e9 --set contact.poisson_ratio=0.2",
                             "5269325876480142083", "17612068116913008938", "14913447039225206052", "9361170244775483015",
                             "10941416079701461999", "8694218733474912693"}),
    [](const ::testing::TestParamInfo<Pinned>& param) { return std::string(param.param.name); });

}  // namespace
