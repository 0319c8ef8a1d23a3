// The plate's scenario keys: read into the spec, and every bad value refused with one line
// naming its key (exit 2 from intrude run, before anything is written).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/scenario.hpp"
#include "protocol/scenario_physics.hpp"
#include "run_executable.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;

const char* kPlate = R"(
seed = 7
[intruder]
shape = "plate"
length = 0.03
width = 0.02
thickness = 0.004
speeds = [0.5]
max_depth = 0.02
)";

const char* kRod = R"(
[intruder]
speeds = [0.5]
max_depth = 0.02
)";

std::string error_of(const char* text, const std::vector<std::string>& overrides) {
  try {
    toml::table t = toml::parse(text);
    for (const auto& o : overrides) apply_override(t, o);
    load_scenario(t);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(PlateScenario, ReadsSizeTiltAndDirection) {
  toml::table t = toml::parse(kPlate);
  apply_override(t, "intruder.attack_angle_deg=45.0");
  apply_override(t, "intruder.direction_deg=-60.0");
  const Scenario s = load_scenario(t);
  EXPECT_EQ(s.intruder.shape, IntruderShape::plate);
  EXPECT_DOUBLE_EQ(s.intruder.length_m, 0.03);
  EXPECT_DOUBLE_EQ(s.intruder.width_m, 0.02);
  EXPECT_DOUBLE_EQ(s.intruder.thickness_m, 0.004);
  EXPECT_DOUBLE_EQ(s.intruder.attack_angle_deg, 45.0);
  EXPECT_DOUBLE_EQ(s.intruder.direction_deg, -60.0);
  // The analysis's diameter: the disk of the plate's area.
  EXPECT_NEAR(M_PI / 4.0 * s.intruder.diameter_m * s.intruder.diameter_m, 0.03 * 0.02, 1e-18);
  const Scenario flat = load_scenario(toml::parse(kPlate));
  EXPECT_EQ(flat.intruder.attack_angle_deg, 0.0);
  EXPECT_EQ(flat.intruder.direction_deg, -90.0);
}

struct Bad {
  const char* name;
  const char* base;
  std::vector<std::string> overrides;
  const char* must_name;
};

const std::vector<Bad> kBad = {
    {"negative length", kPlate, {"intruder.length=-0.03"}, "intruder.length"},
    {"zero width", kPlate, {"intruder.width=0.0"}, "intruder.width"},
    {"negative thickness", kPlate, {"intruder.thickness=-0.001"}, "intruder.thickness"},
    {"thickness not a number", kPlate, {"intruder.thickness=\"thin\""}, "intruder.thickness"},
    {"tilt beyond 90", kPlate, {"intruder.attack_angle_deg=95.0"}, "intruder.attack_angle_deg"},
    {"tilt below -90", kPlate, {"intruder.attack_angle_deg=-91.0"}, "intruder.attack_angle_deg"},
    {"direction beyond 180", kPlate, {"intruder.direction_deg=200.0"}, "intruder.direction_deg"},
    {"sideways drag", kPlate, {"intruder.direction_deg=0.0"}, "intruder.direction_deg"},
    {"upward pull", kPlate, {"intruder.direction_deg=90.0"}, "intruder.direction_deg"},
    {"backward sideways drag", kPlate, {"intruder.direction_deg=180.0"}, "intruder.direction_deg"},
    {"so oblique it leaves the box", kPlate, {"intruder.direction_deg=-30.0"}, "intruder.direction_deg"},
    {"wider than the box", kPlate, {"intruder.width=0.2"}, "intruder.width"},
    {"longer than the box", kPlate, {"intruder.length=0.2"}, "intruder.length"},
    {"a plate's diameter", kPlate, {"intruder.diameter=0.02"}, "intruder.diameter"},
    {"a plate in free flight", kPlate, {"intruder.mode=\"free-flight\"", "intruder.mass=0.1"}, "intruder.mode"},
    {"a plate without a length", kRod, {"intruder.shape=\"plate\"", "intruder.width=0.02", "intruder.thickness=0.004"},
     "intruder.length"},
    {"a rod's tilt", kRod, {"intruder.attack_angle_deg=10.0"}, "intruder.attack_angle_deg"},
    {"a rod's direction", kRod, {"intruder.direction_deg=-60.0"}, "intruder.direction_deg"},
    {"a rod's length", kRod, {"intruder.length=0.03"}, "intruder.length"},
};

TEST(PlateScenario, BadValuesNameTheKeyOnOneLine) {
  for (const Bad& c : kBad) {
    SCOPED_TRACE(c.name);
    const std::string message = error_of(c.base, c.overrides);
    EXPECT_NE(message.find(c.must_name), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_EQ(error_of(kPlate, {"intruder.direction_deg=-60.0", "intruder.attack_angle_deg=-45.0"}), "(accepted)");
}

// Through the command line: exit 2, one line naming the key, no study folder written.
TEST(PlateScenario, IntrudeRunExitsTwoNamingTheKey) {
  const fs::path out = fs::temp_directory_path() / "intrude_plate_scenario_refused";
  fs::remove_all(out);
  const std::string base = std::string("run ") + INTRUDE_TEST_DATA_DIR + "/tiny_plate.toml --quiet --out " + out.string() + " ";
  for (const auto& [set, key] : std::vector<std::pair<std::string, std::string>>{
           {"--set intruder.thickness=-0.002", "intruder.thickness"},
           {"--set intruder.attack_angle_deg=120", "intruder.attack_angle_deg"},
           {"--set intruder.direction_deg=10", "intruder.direction_deg"},
           {"--set intruder.diameter=0.008", "intruder.diameter"}}) {
    SCOPED_TRACE(set);
    const test::Outcome o = test::run_intrude(base + set);
    EXPECT_EQ(o.exit_code, 2) << o.err;
    EXPECT_NE(o.err.find(key), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_FALSE(fs::exists(out / "summary.json"));
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace intrude
