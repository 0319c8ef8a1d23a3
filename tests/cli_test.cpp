// The `intrude impact` command as a user runs it: shipped examples, analytic agreement through
// the CLI, and malformed specs that must exit with code 2 and one line naming the key.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

#include "test_support.hpp"

#include "run_executable.hpp"

namespace {

using intrude::test::Outcome;
using intrude::test::run_intrude;

std::string write_spec(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("intrude_spec_" + name + ".toml");
  std::ofstream(path) << text;
  return path.string();
}

const std::string kGoodSpec = R"(
[contact]
law = "hertz-mindlin"
friction = 0.0
restitution = 1.0

[[sphere]]
radius = 0.1
density = 2699.0
young_modulus = 7.0e10
poisson_ratio = 0.3
position = [0.0, 0.0, 0.1]
velocity = [0.0, 0.0, -0.2]

[plane]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
)";

TEST(ImpactCli, AgreesWithChungOoiTest2) {
  const Outcome o = run_intrude("impact " + write_spec("good", kGoodSpec));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const auto r = nlohmann::json::parse(o.out);
  const auto expected = intrude::test::load_verification("A2_chung_ooi_test2_sphere_plane.json")["cases"]["aluminium_alloy_rigid"]["analytic"];
  EXPECT_NEAR(r["max_overlap_m"].get<double>(), expected["dmax"].get<double>(), 0.01 * expected["dmax"].get<double>());
  EXPECT_NEAR(r["max_normal_force_N"].get<double>(), expected["Fmax"].get<double>(), 0.01 * expected["Fmax"].get<double>());
  EXPECT_NEAR(r["contact_duration_s"].get<double>(), expected["tc"].get<double>(), 0.02 * expected["tc"].get<double>());
  EXPECT_NEAR(r["normal_restitution"].get<double>(), 1.0, 0.002);
  EXPECT_TRUE(r["tangential_restitution"].is_null());
  ASSERT_EQ(r["spheres"].size(), 1u);
}

TEST(ImpactCli, ShippedExamplesRun) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(INTRUDE_EXAMPLES_DIR) + "/impact")) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    const Outcome o = run_intrude("impact " + entry.path().string());
    EXPECT_EQ(o.exit_code, 0) << o.err;
    const auto r = nlohmann::json::parse(o.out);
    for (const char* key : {"contact_duration_s", "max_overlap_m", "max_normal_force_N", "normal_restitution",
                            "tangential_restitution", "spheres"}) {
      EXPECT_TRUE(r.contains(key)) << key;
    }
    EXPECT_GT(r["max_overlap_m"].get<double>(), 0.0);
    ++count;
  }
  EXPECT_GE(count, 3);
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

struct BadSpec {
  const char* name;
  std::string text;
  const char* key;  // the message must name it
};

TEST(ImpactCli, MalformedSpecsExitTwoNamingTheKey) {
  const std::vector<BadSpec> cases = {
      {"unknown_key", replace(kGoodSpec, "density = 2699.0", "density = 2699.0\ndensty = 1.0"), "sphere[0].densty"},
      {"typo_suggests", replace(kGoodSpec, "friction = 0.0", "frictoin = 0.0"), "did you mean 'contact.friction'"},
      {"wrong_type", replace(kGoodSpec, "radius = 0.1", "radius = \"big\""), "sphere[0].radius"},
      {"negative_radius", replace(kGoodSpec, "radius = 0.1", "radius = -0.1"), "sphere[0].radius"},
      {"missing_material", replace(kGoodSpec, "young_modulus = 7.0e10\n", ""), "sphere[0].young_modulus"},
      {"missing_poisson", replace(kGoodSpec, "poisson_ratio = 0.3\n", ""), "sphere[0].poisson_ratio"},
      {"bad_poisson", replace(kGoodSpec, "poisson_ratio = 0.3", "poisson_ratio = 0.7"), "sphere[0].poisson_ratio"},
      {"missing_radius", replace(kGoodSpec, "radius = 0.1\n", ""), "sphere[0].radius"},
      {"bad_law", replace(kGoodSpec, "\"hertz-mindlin\"", "\"hooke\""), "contact.law"},
      {"negative_friction", replace(kGoodSpec, "friction = 0.0", "friction = -0.1"), "contact.friction"},
      {"restitution_above_one", replace(kGoodSpec, "restitution = 1.0", "restitution = 1.5"), "contact.restitution"},
      {"position_not_vector", replace(kGoodSpec, "position = [0.0, 0.0, 0.1]", "position = [0.0, 0.1]"), "sphere[0].position"},
      {"overlapping_start", replace(kGoodSpec, "position = [0.0, 0.0, 0.1]", "position = [0.0, 0.0, 0.05]"), "sphere[0].position"},
      {"timestep_too_large", "timestep = 1e-4\n" + kGoodSpec, "timestep"},
      {"no_sphere", "[contact]\nlaw = \"hertz-mindlin\"\n", "sphere"},
      {"history_missing_kn", replace(kGoodSpec, "law = \"hertz-mindlin\"", "law = \"hertz-history\""), "contact.kn"},
      {"never_meet", replace(kGoodSpec, "velocity = [0.0, 0.0, -0.2]", "velocity = [0.0, 0.0, 0.2]"), "velocity"},
      {"not_toml", "[contact\nlaw = ", "not valid TOML"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const Outcome o = run_intrude("impact " + write_spec(c.name, c.text));
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_NE(o.err.find(c.key), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_TRUE(o.out.empty());
  }
}

TEST(ImpactCli, MissingFileAndBadFlagsExitTwo) {
  EXPECT_EQ(run_intrude("impact /nonexistent/spec.toml").exit_code, 2);
  EXPECT_EQ(run_intrude("impact").exit_code, 2);
  EXPECT_EQ(run_intrude("frobnicate").exit_code, 2);
  EXPECT_EQ(run_intrude("--help").exit_code, 0);
}

}  // namespace
