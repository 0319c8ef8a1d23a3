// Scenario parsing and validation: defaults, overrides, and bad input naming its key.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "io/scenario.hpp"
#include "io/scenario_fingerprint.hpp"
#include "io/toml_section.hpp"
#include "protocol/scenario_physics.hpp"

namespace intrude {
namespace {

const char* kMinimal = R"(
seed = 7
[grains]
diameter = 0.002
[intruder]
speeds = [0.5, 1.0]
max_depth = 0.02
)";

TEST(Scenario, DefaultsAreThePapersSystem) {
  const Scenario s = parse_scenario(toml::parse(kMinimal));
  EXPECT_EQ(s.seed, 7u);
  EXPECT_DOUBLE_EQ(s.gravity_m_s2, 9.81);
  EXPECT_DOUBLE_EQ(s.grains.density_kg_m3, 3000.0);
  EXPECT_EQ(s.contact.law, ContactLawKind::hertz_history);
  EXPECT_DOUBLE_EQ(s.contact.kn_pa, 1e9);
  EXPECT_DOUBLE_EQ(s.contact.kt_pa, 2.0 / 7.0 * 1e9);
  EXPECT_DOUBLE_EQ(s.contact.gamma_t, 0.5 * s.contact.gamma_n);
  EXPECT_DOUBLE_EQ(s.contact.friction, 0.3);
  EXPECT_DOUBLE_EQ(s.intruder.diameter_m, 0.02);
  EXPECT_EQ(s.intruder.speeds_m_s, (std::vector<double>{0.5, 1.0}));
}

TEST(Scenario, OverridesByDottedPath) {
  toml::table t = toml::parse(kMinimal);
  apply_override(t, "gravity=4.9");
  apply_override(t, "intruder.diameter=0.016");
  apply_override(t, "intruder.speeds=[0.3]");
  apply_override(t, "contact.law=\"hertz-history\"");
  const Scenario s = parse_scenario(t);
  EXPECT_DOUBLE_EQ(s.gravity_m_s2, 4.9);
  EXPECT_DOUBLE_EQ(s.intruder.diameter_m, 0.016);
  EXPECT_EQ(s.intruder.speeds_m_s, (std::vector<double>{0.3}));
}

std::string error_key(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    toml::table t = toml::parse(text);
    for (const auto& o : overrides) apply_override(t, o);
    load_scenario(t);
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return "(accepted)";
}

struct Bad {
  const char* name;
  std::vector<std::string> overrides;
  const char* must_name;
};

TEST(Scenario, BadInputNamesTheKey) {
  const std::vector<Bad> cases = {
      {"typo in a key", {"grains.diamter=0.002"}, "did you mean 'grains.diameter'"},
      {"unknown top-level key", {"gravty=9.81"}, "did you mean 'gravity'"},
      {"negative diameter", {"grains.diameter=-0.002"}, "grains.diameter"},
      {"negative friction", {"contact.friction=-0.1"}, "contact.friction"},
      {"rod wider than the container", {"intruder.diameter=0.2"}, "intruder.diameter"},
      {"max_depth deeper than the bed", {"intruder.max_depth=0.5"}, "intruder.max_depth"},
      {"empty speed list", {"intruder.speeds=[]"}, "intruder.speeds"},
      {"zero speed", {"intruder.speeds=[0.0, 1.0]"}, "intruder.speeds"},
      {"negative speed", {"intruder.speeds=[-1.0]"}, "intruder.speeds"},
      {"time step above t_c/10", {"run.timestep=1e-5"}, "run.timestep"},
      {"wrong type", {"gravity=\"strong\""}, "gravity"},
      {"wrong type for a table", {"grains=3"}, "grains"},
      {"speeds not an array", {"intruder.speeds=1.0"}, "intruder.speeds"},
      {"missing required key", {"contact.law=\"hertz-mindlin\""}, "contact.young_modulus"},
      {"unknown law", {"contact.law=\"hooke\""}, "contact.law"},
      {"unknown shape", {"intruder.shape=\"cube\""}, "intruder.shape"},
      {"unknown container", {"container.shape=\"sphere\""}, "container.shape"},
      {"polydispersity beyond size ratio 3", {"grains.polydispersity=1.5"}, "grains.polydispersity"},
      {"fractional threads", {"threads=1.5"}, "threads"},
      {"negative seed", {"seed=-1"}, "seed"},
      {"bed above container", {"preparation.bed_height=0.5"}, "preparation.bed_height"},
      {"cone half-angle out of range", {"intruder.half_angle_deg=95"}, "intruder.half_angle_deg"},
      {"negative rest speed", {"run.rest_speed=-0.01"}, "run.rest_speed"},
      {"rest buffer below a grain", {"run.rest_speed=0.01", "run.rest_buffer=0.001"}, "largest grain"},
      {"zero rain skin", {"preparation.rain_skin=0"}, "preparation.rain_skin"},
      {"rain skin without a rain", {"preparation.method=\"lattice\"", "preparation.rain_skin=0.001"}, "preparation.rain_skin"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string message = error_key(kMinimal, c.overrides);
    EXPECT_NE(message.find(c.must_name), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

std::string bed_fingerprint(const std::vector<std::string>& overrides) {
  toml::table t = toml::parse(kMinimal);
  for (const auto& o : overrides) apply_override(t, o);
  return study_fingerprints(t, parse_scenario(t)).bed;
}

// The intrusion's resting grains leave the bed alone; the rain's shape it, with run's buffer.
// (A [run] table emptied by the erasures still prints its header, so every case has one.)
TEST(Scenario, TheBedFingerprintHoldsWhatShapesTheBed) {
  const std::string plain = bed_fingerprint({"run.timestep=2e-6"});
  EXPECT_EQ(bed_fingerprint({"run.timestep=2e-6", "run.rest_speed=0.01", "run.rest_buffer=0.008"}), plain);
  EXPECT_NE(bed_fingerprint({"run.timestep=2e-6", "preparation.rain_skin=0.0012"}), plain);
  const std::string rain_rest = bed_fingerprint({"run.timestep=2e-6", "preparation.rest_speed=0.01"});
  EXPECT_NE(rain_rest, plain);
  EXPECT_NE(bed_fingerprint({"run.timestep=2e-6", "preparation.rest_speed=0.01", "run.rest_buffer=0.008"}), rain_rest);
}

TEST(Scenario, MalformedOverride) {
  toml::table t = toml::parse(kMinimal);
  EXPECT_THROW(apply_override(t, "gravity"), InputError);
  EXPECT_THROW(apply_override(t, "gravity=[1,"), InputError);
  EXPECT_THROW(apply_override(t, "seed.x=1"), InputError);
}

}  // namespace
}  // namespace intrude

namespace intrude {
namespace {

TEST(Scenario, ShippedExamplesAreValid) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(INTRUDE_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    // As every command reads a scenario: its mesh or trajectory file relative to its folder.
    toml::table table = toml::parse_file(entry.path().string());
    resolve_scenario_files(table, entry.path().string());
    EXPECT_NO_THROW(load_scenario(table));
    ++count;
  }
  EXPECT_GE(count, 3);
}

TEST(Scenario, Roth2021HasThePapersGeometry) {
  const Scenario s = parse_scenario(toml::parse_file(std::string(INTRUDE_EXAMPLES_DIR) + "/roth2021.toml"));
  const double D = s.intruder.diameter_m;
  // Side boundaries at least 2.5 D from the rod surface.
  EXPECT_GE(0.5 * (s.container.length_x_m - D), 2.5 * D - 1e-12);
  // The paper's five speeds, and at least 5 from 0.5 to 3 m/s for the peak law (issue 18).
  const std::vector<double>& v = s.intruder.speeds_m_s;
  for (double paper : {0.2, 0.5, 1.0, 1.6, 2.0}) EXPECT_NE(std::find(v.begin(), v.end(), paper), v.end()) << paper;
  EXPECT_GE(std::count_if(v.begin(), v.end(), [](double x) { return x >= 0.5 && x <= 3.0; }), 5);
  EXPECT_GE(s.intruder.realizations, 4);
  // 1.6 and 2 m/s reach t~ = (z / v0) sqrt(g / D) = 1.5; every speed ends 2 D above the floor.
  ASSERT_EQ(s.intruder.max_depths_m.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] == 1.6 || v[i] == 2.0) {
      EXPECT_GE(s.intruder.max_depths_m[i], 1.5 * v[i] * std::sqrt(D / s.gravity_m_s2) - 1e-3) << v[i];
    }
    EXPECT_GE(s.preparation.bed_height_m - s.intruder.max_depths_m[i], 2.0 * D - 1e-12) << v[i];
  }
}

}  // namespace
}  // namespace intrude
