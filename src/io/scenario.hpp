#pragma once
// A study's scenario (CONTRACTS.md, "Scenario keys"): plain structs in SI units, parsed and
// validated strictly from TOML. Every key is documented in docs/scenario.md.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <optional>
#include <vector>

#include <toml++/toml.h>

#include "geometry/body_path.hpp"
#include "geometry/triangle_mesh.hpp"
#include "io/impact_spec.hpp"

namespace intrude {

struct GrainSpec {
  double diameter_m = 0.002;
  double polydispersity = 0.1;  // full width of a uniform spread, relative to the mean
  double density_kg_m3 = 3000.0;
};

struct ContactSpec {
  ContactLawKind law = ContactLawKind::hertz_history;
  double friction = 0.3;
  double wall_friction = 0.3;
  bool no_attraction = false;
  // hertz-history
  double kn_pa = 1e9, kt_pa = 2.0 / 7.0 * 1e9, gamma_n = 3e8, gamma_t = 1.5e8;
  // hertz-mindlin
  double young_modulus_pa = 0.0, poisson_ratio = 0.0, restitution = 1.0, tangential_damping_ratio = 0.5;
};

enum class ContainerShape { box, cylinder };

struct ContainerSpec {
  ContainerShape shape = ContainerShape::box;
  double length_x_m = 0.12, length_y_m = 0.12;  // box
  bool periodic = true;                          // box sides periodic (else walls)
  double diameter_m = 0.12;                      // cylinder
  double height_m = 0.2;                         // room above the floor for the pour
};

enum class PreparationMethod { rain, lattice };

struct PreparationSpec {
  PreparationMethod method = PreparationMethod::rain;
  double bed_height_m = 0.04;         // target settled height; sets the grain count
  double guess_packing = 0.6;          // phi used to turn bed_height into a grain count
  // lattice: the loose random fill the pour starts from.
  double insertion_packing = 0.3;
  // rain (docs/scenario.md): grains inserted in a layer rain_fall_height above the growing
  // bed, at rain_flux (solid volume per bed area per time), with a downward rain_speed.
  double rain_flux_m_s = 0.1;
  double rain_fall_height_m = 0.01;
  double rain_speed_m_s = 0.5;
  // The deposition protocol: friction and a contact-stiffness factor used while raining, the
  // time step then (default: run.timestep scaled with the contact time), and the time over
  // which the stiffness is ramped back to the real law. unset friction: the real one.
  std::optional<double> friction;
  double stiffness_factor = 0.01;
  std::optional<double> timestep_s;
  double stiffen_time_s = 0.01;
  // A quench after the rain: velocities damped with this e-folding time (0 = none), first while
  // the stiffness is ramped, then until the bed is still; an undamped relaxation follows.
  double quench_time_s = 1e-3;
  // The undamped relaxation between the quenches; default sqrt(d / g).
  std::optional<double> relax_time_s;
  // Settled: the rms grain speed below this, m/s; default a tenth of v_min/320 (the slowest
  // motion the analysis counts at the slowest speed).
  std::optional<double> settled_speed_m_s;
  // Resting grains while the grains rain (the deposit only; engine/rest_zones.hpp): 0 = off;
  // the buffer is run.rest_buffer's.
  double rest_speed_m_s = 0.0;
  // The Verlet skin while the contacts are softened (the deposit, the soft quench, the
  // stiffening); unset: run.skin. The falling grains cross a skin of 0.4 mm in about a dozen
  // steps, so the lists would be rebuilt that often (docs/results/roth2021-preparation.md).
  std::optional<double> rain_skin_m;
  double max_time_s = 2.0;
  // A settled bed from a LAMMPS data file (atom_style sphere) instead of the pour, copied
  // replicate[0] x replicate[1] times side by side; the container's box must match.
  std::string bed_file;  // empty: pour
  int replicate_x = 1, replicate_y = 1;
};

enum class IntruderShape { rod, sphere, cone, plate, mesh };

// How the intruder moves: driven at each of `speeds`; launched at each of `speeds` (impact
// speeds) and stopped by the grains; released at rest on the surface under each of `forces`
// besides its weight; or moved along a prescribed path (velocity and angular velocity against
// time, docs/motion.md).
enum class IntruderMode { constant_speed, free_flight, constant_force, path };

struct IntruderSpec {
  IntruderShape shape = IntruderShape::rod;
  // A plate's diameter is the one of the disk of its area (docs/plates.md): the force-curve
  // analysis scales with it as with the rod's.
  double diameter_m = 0.02;
  double half_angle_rad = 0.5235987755982988;  // cone
  // plate: full length (own x), width (own y) and thickness (own z), m; its tilt about its own
  // y axis (beta > 0 turns its +x end down) and the direction of motion in the x-z plane
  // (gamma = -90: straight down; 0: +x), degrees as in the keys (geometry/angles.hpp turns
  // them into exact unit vectors at multiples of 90).
  double length_m = 0.0, width_m = 0.0, thickness_m = 0.0;
  // mesh: the closed triangle mesh of intruder.mesh_file (STL) scaled by intruder.mesh_scale,
  // in its file's frame; its reference point is the file's origin.
  std::shared_ptr<const TriangleMesh> mesh;
  double attack_angle_deg = 0.0;
  // rod: its axis tilted from the vertical about the world's y (> 0 leans its top towards +x);
  // its bottom centre stays on the z axis.
  double tilt_deg = 0.0;
  double direction_deg = -90.0;
  std::vector<double> speeds_m_s{0.2, 0.5, 1.0, 1.6, 2.0};
  double max_depth_m = 0.05;
  // Optional: each speed's own final depth (one per speed, each at most max_depth), so that slow
  // speeds need not go as deep as the fast ones' crossover.
  std::vector<double> max_depths_m;
  // Optional: each speed's own time step (one per speed), in place of run.timestep; the bed
  // does not depend on it, so one bed serves them all.
  std::vector<double> timesteps_s;
  double start_gap_m = 0.0005;  // tip height above the surface at the start
  // Each speed is run this many times from the same periodic bed, realization k with the bed
  // shifted sideways (protocol/realizations.hpp); those after the first stop at
  // realization_depth (default max_depth).
  int realizations = 1;
  std::optional<double> realization_depth_m;

  IntruderMode mode = IntruderMode::constant_speed;
  // The free-flight and constant-force modes' intruder (the two dynamic modes):
  double mass_kg = 0.0;        // from intruder.mass, or intruder.density times a sphere's volume
  std::vector<double> forces_N;  // constant-force: the downward force besides the weight, one run each
  bool guided = true;          // along z only; false: a free sphere (3 translations and rotation)
  double max_time_s = 0.5;     // the longest a dynamic run goes on after its start
  double sample_interval_s = 1e-5;  // a dynamic run's force.csv row spacing in time

  // The path mode's motion (intruder.path, trajectory_file, or velocity, angular_velocity and
  // duration): knots from time 0, velocity linear in between. speeds then holds one nominal
  // speed, the fastest surface speed of the path (for the time-step check and the run's name).
  std::vector<PathKnot> path;
  // Constant-speed mode: a constant angular velocity about the reference point while driven
  // (intruder.angular_velocity, rad/s); a rod or a cone about z only. Zero: no spin.
  Vec3 spin_rad_s;

  // The free-flight and constant-force modes: the grains move the intruder.
  bool dynamic() const { return mode == IntruderMode::free_flight || mode == IntruderMode::constant_force; }
  bool prescribed_path() const { return mode == IntruderMode::path; }
};

struct RunSpec {
  double timestep_s = 1e-6;
  double skin_m = 4e-4;
  double sample_depth_m = 1e-4;  // force.csv row spacing in depth
  std::vector<double> snapshot_depths_m;  // VTU snapshots of the grains when the tip passes these depths
  // Checkpoints (docs/checkpoints.md): every this much simulated time (0 = off) and every this
  // much wall time (0 = off), at the next chunk boundary; always at the end of each stage.
  double checkpoint_interval_s = 0.0;
  double checkpoint_wall_interval_s = 600.0;
  // Instability guards: the largest overlap, as a fraction of a diameter, before a run stops.
  double max_overlap = 0.05;
  // Skip the parser's dt <= t_c/10 check (for studies of the integrator and for tests); the run
  // is then guarded only by the instability checks.
  bool allow_unsafe_timestep = false;
  // Fault injection for tests: after this engine step the velocity of grain 0 becomes NaN (0 = off).
  std::uint64_t inject_nan_at_step = 0;
  // Resting grains during the intrusion (engine/rest_zones.hpp, docs/rest-zones.md): grains
  // slower than rest_speed, farther than rest_buffer from every faster grain and from the
  // intruder, are held still. 0 = off; rest_buffer defaults to 3 grain diameters.
  double rest_speed_m_s = 0.0;
  std::optional<double> rest_buffer_m;
  // Over MPI ranks (docs/parallel.md): the columns along x and y, as LAMMPS's `processors`;
  // unset, the split with the least halo. Any split gives the same bytes.
  std::optional<std::array<int, 2>> rank_grid;
  // Re-cut the columns at every list build so that each holds as nearly equal a share of the
  // grains and their contacts as whole slabs and rows allow ("load"), or keep equal shares of
  // the box ("even").
  bool rank_balance_load = false;
};

struct Scenario;

// In-situ analysis and the fits of `intrude analyze`. Unset optionals take defaults scaled to
// the grains and the intruder (see docs/scenario.md).
struct AnalysisSpec {
  double sample_depth_m = 5e-4;                       // statistics.csv row spacing in depth
  std::vector<double> field_t_tilde{0.7, 1.0, 1.3};   // coarse-grained fields and bed slices
  std::optional<double> kernel_width_m;               // Gaussian standard deviation; default d/2
  std::optional<double> cell_size_m;                  // field grid spacing; default d/2
  std::optional<double> field_radius_m;               // default 2.5 D, at most half the box
  std::optional<double> smoothing_depth_m;            // force smoothing window; default d
  double alpha_min_t_tilde = 1.2;                     // the per-speed diagnostic alpha starts here
  std::optional<double> floor_clearance_m;            // alpha's window stops this far above the floor; default 2 D
  std::optional<double> stress_patch_m;               // a plate's stress-map patch side (path mode); default 2 d
  std::optional<double> alpha_min_window_m;           // shorter late parts give no alpha; default 5 d
  std::optional<double> peak_fit_min_speed_m_s;       // default 2 v_c
  bool report = true;                                 // intrude run ends with analyze + report
  // A dynamic study's reference: a finished constant-speed study on the same bed, whose alpha
  // gives the quasi-static depth of a constant-force run (absolute path once read).
  std::string alpha_from;
};

struct Scenario {
  std::uint64_t seed = 1;
  double gravity_m_s2 = 9.81;
  int threads = 0;
  GrainSpec grains;
  ContactSpec contact;
  ContainerSpec container;
  PreparationSpec preparation;
  IntruderSpec intruder;
  RunSpec run;
  AnalysisSpec analysis;
};

// Applies `key=value` overrides (dotted paths, TOML values) to a parsed table; throws
// InputError naming the key for a malformed override.
void apply_override(toml::table& table, const std::string& assignment);

// Parses and validates; throws InputError naming the first bad key.
Scenario parse_scenario(const toml::table& table);

}  // namespace intrude
