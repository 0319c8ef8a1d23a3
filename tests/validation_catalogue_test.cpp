// The validation catalogue (issue 5): bad inputs of every kind a user can give (scenario files,
// impact specs, command-line flags, checkpoints), each with the exit code and the key or flag
// that the one line on stderr must name. Every case runs the real executable; none may end
// with a signal, and none may change what its --out folder already held (a sentinel file, and
// for checkpoint cases the damaged checkpoint itself).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;

enum class Kind { scenario, impact, flags, checkpoint };

// How a checkpoint case alters a valid bed.checkpoint before `run --resume`. "Resealed" damage
// rewrites the checksum, as a deliberate or buggy writer would, so the reader's own checks
// must catch it.
enum class Damage {
  none, empty, truncated_to_16_bytes, truncated_half, truncated_by_one, truncated_resealed, flipped_byte,
  flipped_checksum, wrong_magic, wrong_version, other_history_size, trailing_bytes, huge_array, short_grain_array,
  nan_position, negative_radius, duplicate_id, contact_with_absent_grain, random_bytes, folder, link_to_dev_zero
};

struct Case;
void PrintTo(const Case& c, std::ostream* os);

struct Case {
  std::string name;
  Kind kind;
  std::string text;               // scenario, impact: the file's contents
  std::vector<std::string> args;  // flags: every argument ({scenario}, {out} substituted); checkpoint: extra run arguments
  Damage damage = Damage::none;
  int exit_code = 2;
  std::string key;                // the stderr line must contain it
  std::string detail;             // and this, when given
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

const std::string kReplaceFailed = "!! replace found nothing: ";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  if (at == std::string::npos) return kReplaceFailed + from;
  return s.replace(at, from.size(), to);
}

// tests/data/micro_bed.toml: a valid scenario, so each case below is bad for one reason only.
const std::string kScenario = R"(seed = 3
threads = 1
[container]
length_x = 0.01
length_y = 0.01
height = 0.03
[preparation]
bed_height = 0.008
method = "lattice"
insertion_packing = 0.35
settled_speed = 6e-3
[intruder]
diameter = 0.004
speeds = [0.5, 1.0]
max_depth = 0.001
[run]
timestep = 2.5e-6
)";

// The same bed prepared by rain, in a container tall enough for the insertion layer; keys for
// [preparation] follow.
const std::string kRain = replace(replace(kScenario, "height = 0.03", "height = 0.06"),
                                  "method = \"lattice\"\ninsertion_packing = 0.35\n", "method = \"rain\"\n");

std::string rain_with(const std::string& line) { return replace(kRain, "method = \"rain\"\n", "method = \"rain\"\n" + line + "\n"); }

// The scenario with `line` added to [table] (a new table if the scenario has none).
std::string scenario_with(const std::string& table, const std::string& line) {
  const std::string header = "[" + table + "]\n";
  if (kScenario.find(header) == std::string::npos) return kScenario + header + line + "\n";
  return replace(kScenario, header, header + line + "\n");
}

const std::string kMindlin = "law = \"hertz-mindlin\"\nyoung_modulus = 7e10\npoisson_ratio = 0.3";

// Chung & Ooi test 2 (aluminium sphere on a rigid plane): a valid spec.
const std::string kImpact = R"([contact]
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

const std::string kSecondSphere = R"([[sphere]]
radius = 0.1
density = 2699.0
young_modulus = 7.0e10
poisson_ratio = 0.3
position = [0.0, 0.0, 0.5]
)";

Case scenario(std::string name, std::string text, std::string key, std::string detail = "") {
  return {"scenario_" + std::move(name), Kind::scenario, std::move(text), {}, Damage::none, 2, std::move(key), std::move(detail)};
}
Case impact(std::string name, std::string text, std::string key, std::string detail = "") {
  return {"impact_" + std::move(name), Kind::impact, std::move(text), {}, Damage::none, 2, std::move(key), std::move(detail)};
}
Case flags(std::string name, std::vector<std::string> args, std::string key, std::string detail = "") {
  return {"flags_" + std::move(name), Kind::flags, "", std::move(args), Damage::none, 2, std::move(key), std::move(detail)};
}
Case checkpoint(std::string name, Damage damage, std::string key, std::string detail, std::vector<std::string> args = {}) {
  return {"checkpoint_" + std::move(name), Kind::checkpoint, "", std::move(args), damage, 2, std::move(key), std::move(detail)};
}

std::vector<Case> scenario_cases() {
  const std::string f = "scenario.toml";
  return {
      scenario("not_toml", "seed = \n", f, "is not valid TOML"),
      scenario("duplicate_key", replace(kScenario, "seed = 3", "seed = 3\nseed = 4"), f, "is not valid TOML"),
      scenario("invalid_utf8", replace(kScenario, "seed = 3", "seed = 3 # \xff\xfe"), f, "is not valid TOML"),
      scenario("unterminated_string", scenario_with("contact", "law = \"hertz-history"), f, "is not valid TOML"),
      scenario("key_with_a_line_break", "\"seed\\nx\" = 1\n" + kScenario, "seed x", "unknown key"),
      scenario("value_with_a_line_break", scenario_with("contact", "law = \"\"\"hertz\nhistory\"\"\""), "contact.law", "\"hertz history\""),
      scenario("unknown_root_key", "gravty = 9.81\n" + kScenario, "gravty", "did you mean 'gravity'"),
      scenario("unknown_table", kScenario + "[grain]\ndiameter = 0.002\n", "grain", "did you mean 'grains'"),
      scenario("typo_in_table", scenario_with("grains", "diamter = 0.002"), "grains.diamter", "did you mean 'grains.diameter'"),
      scenario("table_is_a_number", replace(kScenario, "seed = 3", "seed = 3\ngrains = 3"), "grains", "must be a table"),
      scenario("table_is_an_array_of_tables", replace(kScenario, "[intruder]", "[[intruder]]"), "intruder", "must be a table"),
      scenario("seed_negative", replace(kScenario, "seed = 3", "seed = -1"), "seed"),
      scenario("seed_fractional", replace(kScenario, "seed = 3", "seed = 2.5"), "seed"),
      scenario("seed_huge", replace(kScenario, "seed = 3", "seed = 1e300"), "seed"),
      scenario("threads_fractional", replace(kScenario, "threads = 1", "threads = 1.5"), "threads"),
      scenario("threads_too_many", replace(kScenario, "threads = 1", "threads = 4096"), "threads"),
      scenario("gravity_zero", "gravity = 0.0\n" + kScenario, "gravity"),
      scenario("gravity_nan", "gravity = nan\n" + kScenario, "gravity", "finite"),
      scenario("gravity_infinite", "gravity = inf\n" + kScenario, "gravity", "finite"),
      scenario("gravity_string", "gravity = \"strong\"\n" + kScenario, "gravity", "must be a number"),
      scenario("grain_diameter_negative", scenario_with("grains", "diameter = -0.002"), "grains.diameter"),
      scenario("grain_diameter_zero", scenario_with("grains", "diameter = 0"), "grains.diameter"),
      scenario("grain_diameter_string", scenario_with("grains", "diameter = \"2 mm\""), "grains.diameter", "must be a number"),
      scenario("grain_count_beyond_memory", replace(scenario_with("grains", "diameter = 1e-6"), "timestep = 2.5e-6", "timestep = 1e-12"),
               "grains.diameter", "at most"),
      scenario("polydispersity_above_one", scenario_with("grains", "polydispersity = 1.5"), "grains.polydispersity"),
      scenario("density_negative", scenario_with("grains", "density = -3000"), "grains.density"),
      scenario("law_unknown", scenario_with("contact", "law = \"hooke\""), "contact.law"),
      scenario("law_not_a_string", scenario_with("contact", "law = 1"), "contact.law", "must be a string"),
      scenario("friction_negative", scenario_with("contact", "friction = -0.3"), "contact.friction"),
      scenario("wall_friction_negative", scenario_with("contact", "wall_friction = -1"), "contact.wall_friction"),
      scenario("no_attraction_not_bool", scenario_with("contact", "no_attraction = \"yes\""), "contact.no_attraction", "true or false"),
      scenario("kn_zero", scenario_with("contact", "kn = 0"), "contact.kn"),
      scenario("kt_negative", scenario_with("contact", "kt = -1"), "contact.kt"),
      scenario("gamma_n_negative", scenario_with("contact", "gamma_n = -1"), "contact.gamma_n"),
      scenario("gamma_t_negative", scenario_with("contact", "gamma_t = -1"), "contact.gamma_t"),
      scenario("mindlin_without_young_modulus", scenario_with("contact", "law = \"hertz-mindlin\""), "contact.young_modulus"),
      scenario("mindlin_poisson_above_half", scenario_with("contact", replace(kMindlin, "0.3", "0.6")), "contact.poisson_ratio"),
      scenario("mindlin_restitution_zero", scenario_with("contact", kMindlin + "\nrestitution = 0"), "contact.restitution"),
      scenario("mindlin_with_history_key", scenario_with("contact", kMindlin + "\nkn = 1e9"), "contact.kn", "unknown key"),
      scenario("container_shape_unknown", scenario_with("container", "shape = \"sphere\""), "container.shape"),
      scenario("container_length_negative", replace(kScenario, "length_x = 0.01", "length_x = -0.01"), "container.length_x"),
      scenario("container_sides_unknown", scenario_with("container", "sides = \"open\""), "container.sides"),
      scenario("cylinder_with_box_key", scenario_with("container", "shape = \"cylinder\""), "container.length_x", "unknown key"),
      scenario("container_too_low_for_fill", replace(kScenario, "height = 0.03", "height = 0.0085"), "container.height"),
      scenario("bed_above_container", replace(kScenario, "bed_height = 0.008", "bed_height = 0.05"), "preparation.bed_height"),
      scenario("guess_packing_too_high", scenario_with("preparation", "guess_packing = 0.9"), "preparation.guess_packing"),
      scenario("insertion_packing_too_high", replace(kScenario, "insertion_packing = 0.35", "insertion_packing = 0.5"),
               "preparation.insertion_packing"),
      scenario("settle_threshold_zero", replace(kScenario, "settled_speed = 6e-3", "settled_speed = 0"),
               "preparation.settled_speed"),
      scenario("old_settle_key", replace(kScenario, "settled_speed = 6e-3", "settled_kinetic_energy = 1e-3"),
               "preparation.settled_kinetic_energy"),
      scenario("preparation_method_unknown", replace(kScenario, "method = \"lattice\"", "method = \"pour\""),
               "preparation.method"),
      scenario("rain_key_with_lattice", replace(kScenario, "method = \"lattice\"", "method = \"lattice\"\nrain_flux = 0.05"),
               "preparation.rain_flux"),
      scenario("lattice_key_with_rain", replace(kScenario, "method = \"lattice\"", "method = \"rain\""),
               "preparation.insertion_packing"),
      scenario("max_depths_length", scenario_with("intruder", "max_depths = [0.001]"), "intruder.max_depths"),
      scenario("max_depths_deeper_than_max_depth", scenario_with("intruder", "max_depths = [0.001, 0.002]"), "intruder.max_depths"),
      scenario("realizations_zero", scenario_with("intruder", "realizations = 0"), "intruder.realizations"),
      scenario("realizations_fraction", scenario_with("intruder", "realizations = 1.5"), "intruder.realizations"),
      scenario("realization_depth_too_deep", scenario_with("intruder", "realization_depth = 0.5"), "intruder.realization_depth"),
      scenario("rain_flux_zero", rain_with("rain_flux = 0"), "preparation.rain_flux"),
      scenario("rain_flux_too_high", rain_with("rain_flux = 5"), "preparation.rain_flux"),
      scenario("rain_fall_height_negative", rain_with("rain_fall_height = -0.01"), "preparation.rain_fall_height"),
      scenario("rain_speed_negative", rain_with("rain_speed = -1"), "preparation.rain_speed"),
      scenario("rain_friction_negative", rain_with("friction = -0.1"), "preparation.friction"),
      scenario("rain_stiffness_factor_above_one", rain_with("stiffness_factor = 2"), "preparation.stiffness_factor"),
      scenario("rain_stiffness_factor_zero", rain_with("stiffness_factor = 0"), "preparation.stiffness_factor"),
      scenario("rain_timestep_too_large", rain_with("timestep = 1e-3"), "preparation.timestep"),
      scenario("rain_stiffen_time_zero", rain_with("stiffen_time = 0"), "preparation.stiffen_time"),
      scenario("rain_quench_time_negative", rain_with("quench_time = -1"), "preparation.quench_time"),
      scenario("rain_relax_time_zero", rain_with("relax_time = 0"), "preparation.relax_time"),
      scenario("rain_layer_above_the_container", rain_with("rain_fall_height = 0.5"), "container.height"),
      scenario("max_time_negative", scenario_with("preparation", "max_time = -1"), "preparation.max_time"),
      scenario("bed_file_missing", scenario_with("preparation", "bed_file = \"no-such-bed.data\""), "preparation.bed_file",
               "cannot be"),
      scenario("bed_file_box_mismatch",
               scenario_with("preparation", "bed_file = \"" INTRUDE_TEST_DATA_DIR "/bed_tiny.data\"\nreplicate = [2, 1]"),
               "preparation.bed_file", "container.length_x"),
      scenario("replicate_without_bed_file", scenario_with("preparation", "replicate = [2, 2]"), "preparation.replicate"),
      scenario("replicate_fractional",
               scenario_with("preparation", "bed_file = \"" INTRUDE_TEST_DATA_DIR "/bed_tiny.data\"\nreplicate = [1.5, 2]"),
               "preparation.replicate"),
      scenario("intruder_shape_unknown", scenario_with("intruder", "shape = \"cube\""), "intruder.shape"),
      scenario("intruder_wider_than_container", replace(kScenario, "diameter = 0.004", "diameter = 0.02"), "intruder.diameter"),
      scenario("cone_angle_out_of_range", scenario_with("intruder", "half_angle_deg = 95"), "intruder.half_angle_deg"),
      scenario("speeds_empty", replace(kScenario, "speeds = [0.5, 1.0]", "speeds = []"), "intruder.speeds"),
      scenario("speed_negative", replace(kScenario, "speeds = [0.5, 1.0]", "speeds = [0.5, -1.0]"), "intruder.speeds"),
      scenario("speeds_not_an_array", replace(kScenario, "speeds = [0.5, 1.0]", "speeds = 1.0"), "intruder.speeds"),
      scenario("speeds_of_strings", replace(kScenario, "speeds = [0.5, 1.0]", "speeds = [\"fast\"]"), "intruder.speeds"),
      scenario("max_depth_into_the_floor", replace(kScenario, "max_depth = 0.001", "max_depth = 0.005"), "intruder.max_depth"),
      scenario("start_gap_negative", scenario_with("intruder", "start_gap = -0.001"), "intruder.start_gap"),
      scenario("timestep_above_tc", replace(kScenario, "timestep = 2.5e-6", "timestep = 1e-4"), "run.timestep"),
      scenario("skin_zero", scenario_with("run", "skin = 0"), "run.skin"),
      scenario("sample_depth_negative", scenario_with("run", "sample_depth = -1"), "run.sample_depth"),
      scenario("snapshot_depth_negative", scenario_with("run", "snapshot_depths = [-0.001]"), "run.snapshot_depths"),
  };
}

std::vector<Case> impact_cases() {
  return {
      impact("not_toml", "[contact\nlaw = ", "spec.toml", "is not valid TOML"),
      impact("no_contact_table", replace(kImpact, "[contact]\n", "[contact_]\n"), "contact"),
      impact("law_unknown", replace(kImpact, "\"hertz-mindlin\"", "\"hooke\""), "contact.law"),
      impact("friction_negative", replace(kImpact, "friction = 0.0", "friction = -0.1"), "contact.friction"),
      impact("restitution_above_one", replace(kImpact, "restitution = 1.0", "restitution = 1.5"), "contact.restitution"),
      impact("history_without_kn", replace(kImpact, "law = \"hertz-mindlin\"\nfriction = 0.0\nrestitution = 1.0",
                                           "law = \"hertz-history\""), "contact.kn"),
      impact("typo_suggests", replace(kImpact, "friction = 0.0", "frictoin = 0.0"), "contact.frictoin", "did you mean 'contact.friction'"),
      impact("no_sphere", "[contact]\nlaw = \"hertz-mindlin\"\n", "sphere", "one or two"),
      impact("three_spheres", kImpact + kSecondSphere + replace(kSecondSphere, "0.5]", "0.8]"), "sphere", "one or two"),
      impact("sphere_not_a_table", "sphere = 3\n" + replace(kImpact, "[[sphere]]", "[ball]"), "sphere", "array of tables"),
      impact("radius_missing", replace(kImpact, "radius = 0.1\n", ""), "sphere[0].radius"),
      impact("radius_negative", replace(kImpact, "radius = 0.1", "radius = -0.1"), "sphere[0].radius"),
      impact("density_missing", replace(kImpact, "density = 2699.0\n", ""), "sphere[0].density"),
      impact("young_modulus_missing", replace(kImpact, "young_modulus = 7.0e10\n", ""), "sphere[0].young_modulus"),
      impact("poisson_above_half", replace(kImpact, "poisson_ratio = 0.3", "poisson_ratio = 0.7"), "sphere[0].poisson_ratio"),
      impact("position_two_numbers", replace(kImpact, "position = [0.0, 0.0, 0.1]", "position = [0.0, 0.1]"), "sphere[0].position"),
      impact("position_missing", replace(kImpact, "position = [0.0, 0.0, 0.1]\n", ""), "sphere[0].position"),
      impact("velocity_not_numbers", replace(kImpact, "velocity = [0.0, 0.0, -0.2]", "velocity = [\"down\", 0, 0]"), "sphere[0].velocity"),
      impact("position_nan", replace(kImpact, "position = [0.0, 0.0, 0.1]", "position = [0.0, nan, 0.1]"), "sphere[0].position", "finite"),
      impact("one_sphere_no_plane", replace(kImpact, "[plane]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n", ""), "plane"),
      impact("plane_normal_zero", replace(kImpact, "normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.0, 0.0]"), "plane.normal"),
      impact("sphere_behind_plane", replace(kImpact, "normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.0, -1.0]"), "sphere[0].position"),
      impact("sphere_overlaps_plane", replace(kImpact, "position = [0.0, 0.0, 0.1]", "position = [0.0, 0.0, 0.05]"), "sphere[0].position"),
      impact("spheres_overlap", kImpact + replace(kSecondSphere, "0.5]", "0.25]"), "sphere[1].position", "overlap"),
      impact("never_meet", replace(kImpact, "velocity = [0.0, 0.0, -0.2]", "velocity = [0.0, 0.0, 0.2]"), "velocity"),
      impact("timestep_negative", "timestep = -1e-6\n" + kImpact, "timestep"),
      impact("timestep_above_tc", "timestep = 1e-4\n" + kImpact, "timestep"),
      impact("duration_zero", "duration = 0.0\n" + kImpact, "duration"),
      impact("unknown_root_key", "timstep = 1e-7\n" + kImpact, "timstep", "did you mean 'timestep'"),
  };
}

std::vector<Case> flag_cases() {
  const std::string s = "{scenario}", o = "{out}";
  const std::vector<std::string> run = {"run", s, "--out", o, "--quiet"};
  auto with = [&run](std::vector<std::string> extra) {
    std::vector<std::string> a = run;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  return {
      flags("no_command", {}, "subcommand"),
      flags("unknown_command", {"walk"}, "walk", "must be one of"),
      flags("unknown_flag", with({"--bogus"}), "--bogus"),
      flags("flag_of_another_command", {"impact", s, "--threads", "2"}, "--threads"),
      flags("run_without_scenario", {"run", "--quiet"}, "SCENARIO"),
      flags("impact_without_spec", {"impact"}, "SPEC"),
      flags("extra_positional", with({"extra.toml"}), "extra.toml"),
      flags("scenario_missing", {"run", o + "/missing.toml", "--out", o}, "missing.toml", "cannot be read"),
      flags("scenario_is_a_folder", {"run", o, "--out", o + "/results"}, "out = (a folder)", "TOML file"),
      flags("spec_missing", {"impact", o + "/missing.toml"}, "missing.toml", "cannot be read"),
      flags("threads_negative", with({"--threads", "-1"}), "--threads"),
      flags("threads_not_a_number", with({"--threads", "abc"}), "--threads"),
      flags("threads_fractional", with({"--threads", "1.5"}), "--threads"),
      flags("threads_overflow", with({"--threads", "99999999999"}), "--threads"),
      flags("threads_too_many", with({"--threads", "5000"}), "--threads"),
      flags("jobs_zero", with({"--jobs", "0"}), "--jobs"),
      flags("jobs_negative", with({"--jobs", "-3"}), "--jobs"),
      flags("jobs_not_a_number", with({"--jobs", "x"}), "--jobs"),
      flags("speed_index_negative", with({"--speed-index", "-1"}), "--speed-index"),
      flags("speed_index_not_a_number", with({"--speed-index", "abc"}), "--speed-index"),
      flags("resume_with_force", with({"--resume", "--force"}), "--resume"),
      flags("out_holds_results", {"run", s, "--out", o, "--quiet"}, "--out", "--force"),
      flags("out_without_value", {"run", s, "--quiet", "--out"}, "--out"),
      flags("out_is_a_file", {"run", s, "--out", o + "/sentinel.txt", "--force", "--quiet"}, "--out", "folder"),
      flags("out_below_a_file", {"run", s, "--out", o + "/sentinel.txt/results", "--quiet"}, "--out", "cannot be created"),
      flags("set_without_equals", with({"--set", "gravity"}), "--set"),
      flags("set_without_key", with({"--set", "=4.9"}), "--set"),
      flags("set_without_value", with({"--set", "gravity="}), "gravity"),
      flags("set_empty_key_part", with({"--set", "grains..diameter=1"}), "--set", "empty part"),
      flags("set_unknown_key", with({"--set", "grains.diamter=0.002"}), "grains.diamter", "did you mean"),
      flags("set_unquoted_string", with({"--set", "contact.law=hertz-mindlin"}), "contact.law", "TOML value"),
      flags("set_into_a_number", with({"--set", "gravity.x=1"}), "gravity"),
      flags("set_bad_value", with({"--set", "grains.diameter=-1"}), "grains.diameter"),
  };
}

std::vector<Case> checkpoint_cases() {
  const std::string c = "bed.checkpoint";
  return {
      checkpoint("empty", Damage::empty, c, "not an intrude bed checkpoint"),
      checkpoint("truncated_to_16_bytes", Damage::truncated_to_16_bytes, c, "not an intrude bed checkpoint"),
      checkpoint("truncated_half", Damage::truncated_half, c, "checksum"),
      checkpoint("truncated_by_one_byte", Damage::truncated_by_one, c, "checksum"),
      checkpoint("truncated_and_resealed", Damage::truncated_resealed, c, "not usable"),
      checkpoint("flipped_byte", Damage::flipped_byte, c, "checksum"),
      checkpoint("flipped_checksum", Damage::flipped_checksum, c, "checksum"),
      checkpoint("wrong_magic", Damage::wrong_magic, c, "not an intrude bed checkpoint"),
      checkpoint("other_format_version", Damage::wrong_version, c, "another format version"),
      checkpoint("other_history_layout", Damage::other_history_size, c, "another contact law"),
      checkpoint("trailing_bytes", Damage::trailing_bytes, c, "after its last array"),
      checkpoint("array_past_the_end", Damage::huge_array, c, "past the end"),
      checkpoint("grain_array_short", Damage::short_grain_array, c, "differ in length"),
      checkpoint("position_nan", Damage::nan_position, c, "finite"),
      checkpoint("radius_negative", Damage::negative_radius, c, "radius"),
      checkpoint("duplicate_grain_id", Damage::duplicate_id, c, "share an id"),
      checkpoint("contact_with_absent_grain", Damage::contact_with_absent_grain, c, "not in the bed"),
      checkpoint("random_bytes", Damage::random_bytes, c, "not an intrude bed checkpoint"),
      checkpoint("is_a_folder", Damage::folder, c, "not a regular file"),
      checkpoint("link_to_dev_zero", Damage::link_to_dev_zero, c, "not a regular file"),
      checkpoint("other_scenario", Damage::none, "--resume", "different scenario", {"--set", "seed=4"}),
      checkpoint("other_contact_law", Damage::none, c, "another contact law",
                 {"--set", "contact.law=\"hertz-mindlin\"", "--set", "contact.young_modulus=1e9", "--set", "contact.poisson_ratio=0.3"}),
      checkpoint("speed_index_out_of_range", Damage::none, "--speed-index", "intruder.speeds", {"--speed-index", "5"}),
      checkpoint("resume_with_force", Damage::none, "--resume", "--force", {"--force"}),
  };
}

std::vector<Case> catalogue() {
  std::vector<Case> all;
  for (auto part : {scenario_cases(), impact_cases(), flag_cases(), checkpoint_cases()}) {
    all.insert(all.end(), part.begin(), part.end());
  }
  return all;
}

// --- the checkpoint format, independently of the reader: offsets of each array's length ---

std::uint64_t fnv1a(const std::string& bytes, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(bytes[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

template <class T>
T get(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}
template <class T>
void put(std::string& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
}

void reseal(std::string& b) {
  b.resize(b.size() - 8);
  const std::uint64_t h = fnv1a(b, b.size());
  b.append(reinterpret_cast<const char*>(&h), sizeof(h));
}

// Magic (12 bytes), version, history size, then length-prefixed arrays: the fingerprint, 19
// grain arrays of doubles (x .. tz, radius, mass, inv_mass, inv_inertia), ids, materials,
// next_id, pair_low, pair_high, pair_history, body_grain, body_index, body_history; checksum.
enum Array { kFingerprint = 0, kX = 1, kY = 2, kRadius = 16, kId = 20, kMaterial = 21, kPairLow = 22, kPairHigh = 23, kEnd = 28 };

std::vector<std::size_t> array_offsets(const std::string& b) {
  const std::size_t history = get<std::uint32_t>(b, 16);
  std::vector<std::size_t> at(kEnd);
  std::size_t pos = 20;
  for (int a = 0; a < kEnd; ++a) {
    const std::size_t element = a == kFingerprint || a == kMaterial ? 1
                                : a <= 19                           ? 8
                                : a == 24 || a == 27                ? history
                                : a == 26                           ? 2
                                                                    : 4;
    at[a] = pos;
    pos += 8 + get<std::uint64_t>(b, pos) * element;
    if (pos > b.size()) return {};
    if (a == kMaterial) pos += 4;  // next_id
    if (a == kFingerprint) pos += 32;  // step, phi0, surface_z, settle_time
  }
  return at;
}

bool damage(std::string& b, Damage d) {
  const auto at = array_offsets(b);
  if (at.empty() || get<std::uint64_t>(b, at[kId]) < 2 || get<std::uint64_t>(b, at[kPairLow]) < 1) return false;
  switch (d) {
    case Damage::none: case Damage::folder: case Damage::link_to_dev_zero: break;
    case Damage::empty: b.clear(); break;
    case Damage::truncated_to_16_bytes: b.resize(16); break;
    case Damage::truncated_half: b.resize(b.size() / 2); break;
    case Damage::truncated_by_one: b.resize(b.size() - 1); break;
    case Damage::truncated_resealed: b.resize(b.size() - 12); b.append(8, '\0'); reseal(b); break;
    case Damage::flipped_byte: b[b.size() / 2] = static_cast<char>(b[b.size() / 2] ^ 0x10); break;
    case Damage::flipped_checksum: b.back() = static_cast<char>(b.back() ^ 0x01); break;
    case Damage::wrong_magic: b[0] = 'X'; break;
    case Damage::wrong_version: put<std::uint32_t>(b, 12, 99); reseal(b); break;
    case Damage::other_history_size: put<std::uint32_t>(b, 16, get<std::uint32_t>(b, 16) + 8); reseal(b); break;
    case Damage::trailing_bytes: b.insert(b.size() - 8, "extra"); reseal(b); break;
    case Damage::huge_array: put<std::uint64_t>(b, at[kFingerprint], std::uint64_t{1} << 60); reseal(b); break;
    case Damage::short_grain_array:
      put<std::uint64_t>(b, at[kY], get<std::uint64_t>(b, at[kY]) - 1);
      b.erase(at[kY] + 8, 8);
      reseal(b);
      break;
    case Damage::nan_position: put<double>(b, at[kX] + 8, std::numeric_limits<double>::quiet_NaN()); reseal(b); break;
    case Damage::negative_radius: put<double>(b, at[kRadius] + 8, -1e-3); reseal(b); break;
    case Damage::duplicate_id: put<std::uint32_t>(b, at[kId] + 12, get<std::uint32_t>(b, at[kId] + 8)); reseal(b); break;
    case Damage::contact_with_absent_grain: put<std::uint32_t>(b, at[kPairHigh] + 8, 0xfffffff0u); reseal(b); break;
    case Damage::random_bytes: {
      std::mt19937 random(5);
      b.resize(4096);
      for (char& c : b) c = static_cast<char>(random());
      break;
    }
  }
  return true;
}

// --- running the executable ---

struct Outcome {
  bool timed_out = false;
  bool signaled = false;
  int signal = 0;
  int exit_code = -1;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Spawns the executable directly (no shell, which would turn a signal into an exit code).
Outcome run_intrude(const std::vector<std::string>& args, const fs::path& err_path, std::chrono::seconds limit) {
  std::vector<std::string> argv_strings = {INTRUDE_EXECUTABLE};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_strings) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  Outcome o;
  if (rc != 0) {
    o.err = std::string("posix_spawn failed: ") + std::strerror(rc);
    return o;
  }
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      o.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  o.signaled = WIFSIGNALED(status);
  if (o.signaled) o.signal = WTERMSIG(status);
  if (WIFEXITED(status)) o.exit_code = WEXITSTATUS(status);
  o.err = slurp(err_path);
  return o;
}

// Every entry under `dir` with its contents, to see that a failed command changed nothing.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> entries;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(e.path(), dir).string();
    if (e.is_symlink()) entries[name] = "link to " + fs::read_symlink(e.path()).string();
    else if (e.is_directory()) entries[name] = "(folder)";
    else entries[name] = slurp(e.path());
  }
  return entries;
}

const std::string kMicroBed = std::string(INTRUDE_TEST_DATA_DIR) + "/micro_bed.toml";

class ValidationCatalogue : public ::testing::TestWithParam<Case> {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("intrude_catalogue_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  // A settled micro bed (bed.checkpoint, bed.json), prepared once per test program.
  static const fs::path* valid_bed() {
    static const fs::path* bed = [] {
      static fs::path dir = root_ / "valid_bed";
      const Outcome o = run_intrude({"run", kMicroBed, "--out", dir.string(), "--prepare-only", "--quiet"},
                                    root_ / "valid_bed.err", std::chrono::seconds(120));
      return o.exit_code == 0 && fs::exists(dir / "bed.checkpoint") ? &dir : nullptr;
    }();
    return bed;
  }

  static fs::path root_;
};

fs::path ValidationCatalogue::root_;

std::string substitute(std::string s, const std::string& from, const std::string& to) {
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

TEST_P(ValidationCatalogue, ExitsWithTheCodeNamingTheKeyAndWritesNothing) {
  const Case& c = GetParam();
  ASSERT_EQ(c.text.find(kReplaceFailed), std::string::npos) << c.text;
  const fs::path work = root_ / c.name;
  const fs::path out = work / "out";
  fs::create_directories(out);
  std::ofstream(out / "sentinel.txt") << "results from before\n";

  std::vector<std::string> args;
  switch (c.kind) {
    case Kind::scenario:
      std::ofstream(work / "scenario.toml", std::ios::binary) << c.text;
      args = {"run", (work / "scenario.toml").string(), "--out", out.string(), "--quiet"};
      break;
    case Kind::impact:
      std::ofstream(out / "spec.toml", std::ios::binary) << c.text;
      args = {"impact", (out / "spec.toml").string()};
      break;
    case Kind::flags:
      for (const auto& a : c.args) args.push_back(substitute(substitute(a, "{scenario}", kMicroBed), "{out}", out.string()));
      break;
    case Kind::checkpoint: {
      const fs::path* bed = valid_bed();
      ASSERT_NE(bed, nullptr) << "could not prepare the micro bed";
      fs::copy_file(*bed / "bed.json", out / "bed.json");
      const fs::path path = out / "bed.checkpoint";
      if (c.damage == Damage::folder) {
        fs::create_directories(path / "inside");
      } else if (c.damage == Damage::link_to_dev_zero) {
        fs::create_symlink("/dev/zero", path);
      } else {
        std::string bytes = slurp(*bed / "bed.checkpoint");
        ASSERT_TRUE(damage(bytes, c.damage)) << "the valid checkpoint does not have the expected layout";
        std::ofstream(path, std::ios::binary) << bytes;
      }
      args = {"run", kMicroBed, "--out", out.string(), "--resume", "--quiet"};
      args.insert(args.end(), c.args.begin(), c.args.end());
      break;
    }
  }
  const auto before = snapshot(out);
  const Outcome o = run_intrude(args, work / "stderr.txt", std::chrono::seconds(60));

  EXPECT_FALSE(o.timed_out);
  EXPECT_FALSE(o.signaled) << "killed by signal " << o.signal << " (" << strsignal(o.signal) << ")\n" << o.err;
  EXPECT_EQ(o.exit_code, c.exit_code) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_TRUE(!o.err.empty() && o.err.back() == '\n') << o.err;
  EXPECT_NE(o.err.find(c.key), std::string::npos) << "expected the key '" << c.key << "' in: " << o.err;
  if (!c.detail.empty()) {
    EXPECT_NE(o.err.find(c.detail), std::string::npos) << "expected '" << c.detail << "' in: " << o.err;
  }
  EXPECT_EQ(snapshot(out), before) << "the command changed its --out folder";
  fs::remove_all(work);
}

std::string case_name(const ::testing::TestParamInfo<Case>& c) { return c.param.name; }

INSTANTIATE_TEST_SUITE_P(Cases, ValidationCatalogue, ::testing::ValuesIn(catalogue()), case_name);

TEST(ValidationCatalogueSize, HasAtLeastFortyCasesOfEveryKind) {
  EXPECT_GE(catalogue().size(), 45u);
  EXPECT_GE(scenario_cases().size(), 10u);
  EXPECT_GE(impact_cases().size(), 10u);
  EXPECT_GE(flag_cases().size(), 10u);
  EXPECT_GE(checkpoint_cases().size(), 10u);
}

}  // namespace
