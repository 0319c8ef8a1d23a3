#include "app/export_lammps_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "contact/hertz_history.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/bed_checkpoint.hpp"
#include "io/lammps_data.hpp"
#include "io/scenario.hpp"
#include "protocol/scenario_physics.hpp"
#include "io/toml_section.hpp"
#include "protocol/pour.hpp"

namespace intrude {

namespace {

namespace fs = std::filesystem;

// The lines both scripts share: the grains' law, the floor, and the top of the grains under
// the intruder's footprint (within D/2 + d of the axis, as intrude starts it).
std::string pair_law(const ContactSpec& c) {
  return fmt::format("pair_style gran/hertz/history {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 1\npair_coeff * *\n", c.kn_pa, c.kt_pa,
                     c.gamma_n, c.gamma_t, c.friction);
}

std::string floor_wall(const ContactSpec& c) {
  return fmt::format("fix floor all wall/gran hertz/history {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 1 zplane 0.0 NULL\n", c.kn_pa,
                     c.kt_pa, c.gamma_n, c.gamma_t, c.wall_friction);
}

std::string highest_grain_under_intruder(const Scenario& sc) {
  return fmt::format("compute prad all property/atom radius\n"
                     "variable top atom (x^2+y^2<(v_R+{:.17g})^2)*(z+c_prad)\ncompute ctop all reduce max v_top\n",
                     sc.grains.diameter_m);
}

// The LAMMPS input: the grains' law (gran/hertz/history, tangential damping on), the floor as
// wall/gran, the rod as a moving cylinder region (side out: flat bottom and side) with
// wall/gran/region, nve/sphere, and the rod's force averaged over each sample's steps.
std::string input_script(const Scenario& sc, double surface_z, double v0, bool periodic) {
  const ContactSpec& c = sc.contact;
  const double dt = sc.run.timestep_s;
  const auto every = std::max<long long>(1, std::llround(sc.run.sample_depth_m / (v0 * dt)));
  std::string s;
  s += "# Written by intrude export-lammps: the same bed, law, time step and skin as the intrude study.\n";
  s += "# lmp -in in.intrude [-var nfix N]   (nfix > 0: run exactly N rod steps, for timing)\n";
  s += "variable nfix index 0\n";
  s += fmt::format("variable v0 index {:.17g}\nvariable zsurf equal {:.17g}\nvariable dmax equal {:.17g}\n", v0, surface_z,
                   sc.intruder.max_depth_m);
  s += fmt::format("variable R equal {:.17g}\nvariable dt equal {:.17g}\n", 0.5 * sc.intruder.diameter_m, dt);
  s += "units si\natom_style sphere\natom_modify map array\n";
  s += periodic ? "boundary p p f\n" : "boundary f f f\n";
  // Ranks split the bed sideways only: split in z, most of them would hold empty space.
  s += "processors * * 1\n";
  s += "newton off\ncomm_modify vel yes\nread_data bed.data\n";
  s += pair_law(c);
  s += fmt::format("neighbor {:.17g} bin\nneigh_modify delay 0 every 1 check yes\ntimestep ${{dt}}\n", sc.run.skin_m);
  s += fmt::format("fix grav all gravity {:.17g} vector 0 0 -1\nfix integ all nve/sphere\n", sc.gravity_m_s2);
  s += floor_wall(c);
  s += highest_grain_under_intruder(sc);
  s += "thermo_style custom step time atoms ke c_ctop cpu\nrun 0\n";
  s += fmt::format("variable ztip0 equal $(c_ctop+{:.17g})\n", sc.intruder.start_gap_m);
  s += "variable dz equal -${v0}*step*${dt}\nvariable ztip equal ${ztip0}+v_dz\nvariable depth equal ${zsurf}-v_ztip\n";
  s += fmt::format("region rod cylinder z 0 0 ${{R}} ${{ztip0}} {:.17g} side out move NULL NULL v_dz units box\n", sc.container.height_m);
  s += fmt::format("fix rod all wall/gran/region hertz/history {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 1 region rod contacts\n", c.kn_pa,
                   c.kt_pa, c.gamma_n, c.gamma_t, c.wall_friction);
  s += "compute frod all reduce sum f_rod[2] f_rod[3] f_rod[4] f_rod[1]\n";
  s += "variable Fx equal -c_frod[1]\nvariable Fy equal -c_frod[2]\nvariable Fz equal -c_frod[3]\nvariable nc equal c_frod[4]\n";
  s += fmt::format("fix fout all ave/time 1 {0} {0} v_ztip v_depth v_Fz v_Fx v_Fy v_nc file force_lammps.dat\n", every);
  s += "thermo_style custom step time atoms v_depth v_Fz v_nc ke cpu spcpu\nthermo 2000\nthermo_modify lost warn norm no flush yes\n";
  s += "reset_timestep 0\n";
  s += "variable nint equal ceil((${dmax}+${ztip0}-${zsurf})/(${v0}*${dt}))\n";
  s += "if \"${nfix} > 0\" then \"variable nrun equal ${nfix}\" else \"variable nrun equal ${nint}\"\n";
  s += "run ${nrun}\n";
  return s;
}

// The free-flight counterpart (issue 20): the intruder, a free sphere, as one more LAMMPS atom
// of its own type, size and density, started as intrude starts it (its bottom start_gap above
// the highest grain within D/2 + d of the axis, at -v0), everything moved by nve/sphere under
// gravity, with multi-cutoff neighbour lists for the big atom. Grain-sphere contacts then take
// LAMMPS's pair law, R* = R1 R2/(R1 + R2) and m* = m1 m2/(m1 + m2), where intrude's body contact
// takes the grain's own radius and mass (docs/results/impact.md). Written: the sphere's height,
// vertical speed and vertical force (with its weight) averaged over each row's steps, as
// intrude's force.csv rows; the run halts at the first 1,000-step boundary after the sphere's
// downward speed falls below 1 % of v0.
std::string free_flight_script(const Scenario& sc, double surface_z, double v0) {
  const ContactSpec& c = sc.contact;
  const IntruderSpec& in = sc.intruder;
  const double dt = sc.run.timestep_s;
  const double radius = 0.5 * in.diameter_m;
  const double density = in.mass_kg / (M_PI / 6.0 * std::pow(in.diameter_m, 3));
  const auto every = std::max<long long>(1, std::llround(in.sample_interval_s / dt));
  std::string s;
  s += "# Written by intrude export-lammps: the free-flight case on the same bed, law, time step and skin.\n";
  s += fmt::format("variable v0 index {:.17g}\nvariable zsurf equal {:.17g}\nvariable R equal {:.17g}\nvariable dt equal {:.17g}\n", v0,
                   surface_z, radius, dt);
  s += "units si\natom_style sphere\natom_modify map array\nboundary p p f\nprocessors * * 1\n";
  s += "newton off\nread_data bed.data extra/atom/types 1\n";
  s += fmt::format("neighbor {:.17g} multi\ncomm_modify mode multi vel yes\nneigh_modify delay 0 every 1 check yes\n", sc.run.skin_m);
  s += pair_law(c) + "timestep ${dt}\n";
  s += highest_grain_under_intruder(sc);
  s += "thermo_style custom step time atoms c_ctop\nrun 0\n";
  s += fmt::format("variable zc0 equal $(c_ctop+{:.17g}+v_R)\n", in.start_gap_m);
  s += "create_atoms 2 single 0 0 ${zc0} units box\ngroup ball type 2\n";
  s += fmt::format("set type 2 diameter {:.17g} density {:.17g}\n", in.diameter_m, density);
  s += "velocity ball set 0 0 -${v0} units box\n";
  s += fmt::format("fix grav all gravity {:.17g} vector 0 0 -1\nfix integ all nve/sphere\n", sc.gravity_m_s2);
  s += floor_wall(c);
  s += "compute zb ball reduce max z\ncompute vb ball reduce sum vz\ncompute fb ball reduce sum fz\n";
  s += "variable depth equal ${zsurf}-(c_zb-${R})\nvariable speed equal -c_vb\n";
  s += fmt::format("fix fout all ave/time 1 {0} {0} v_depth v_speed c_fb file ball_lammps.dat\n", every);
  s += "variable vstop equal 0.01*${v0}\nfix halt all halt 1000 v_speed < ${vstop} error continue\n";
  s += "thermo_style custom step time atoms v_depth v_speed c_fb cpu\nthermo 2000\nthermo_modify lost warn norm no flush yes\n";
  s += "reset_timestep 0\n";
  s += fmt::format("run {}\n", static_cast<long long>(std::ceil(in.max_time_s / dt)));
  return s;
}

}  // namespace

void export_lammps(const ExportLammpsOptions& o) {
  toml::table table = parse_toml_file(o.scenario_path);
  for (const auto& assignment : o.overrides) apply_override(table, assignment);
  resolve_scenario_files(table, o.scenario_path);
  const Scenario sc = load_scenario(table);
  if (sc.contact.law != ContactLawKind::hertz_history) {
    throw InputError("contact.law", "hertz-mindlin", "export-lammps writes gran/hertz/history; only \"hertz-history\" maps onto it");
  }
  if (sc.container.shape != ContainerShape::box || !sc.container.periodic) {
    throw InputError("container", "(walls or cylinder)", "export-lammps writes a periodic box; use container.sides = \"periodic\"");
  }
  if (!(o.v0_m_s > 0.0 && std::isfinite(o.v0_m_s))) throw InputError("--speed", fmt::format("{:g}", o.v0_m_s), "must be > 0 (m/s)");
  if (sc.intruder.mode == IntruderMode::constant_force) {
    throw InputError("intruder.mode", "\"constant-force\"", "export-lammps writes the constant-speed and free-flight cases only");
  }
  if (sc.intruder.shape == IntruderShape::plate || sc.intruder.shape == IntruderShape::mesh) {
    throw InputError("intruder.shape", sc.intruder.shape == IntruderShape::plate ? "\"plate\"" : "\"mesh\"",
                     "export-lammps writes the rod, sphere and cone only");
  }
  if (sc.intruder.mode == IntruderMode::free_flight && (sc.intruder.shape != IntruderShape::sphere || sc.intruder.guided)) {
    throw InputError("intruder.shape", "(a guided or non-sphere intruder)",
                     "export-lammps writes a free-flight intruder as a LAMMPS atom: a sphere with intruder.guided = false");
  }
  const fs::path dir(o.study_dir);
  const BedCheckpoint<HertzHistoryLaw::History> bed = read_bed_checkpoint<HertzHistoryLaw::History>((dir / "bed.checkpoint").string());
  const fs::path out = o.out_dir ? fs::path(*o.out_dir) : dir / "lammps";
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError("--out", out.string(), "cannot be created: " + ec.message());
  const Container container = make_container(sc);
  write_file_atomically((out / "bed.data").string(), lammps_data_text(bed.particles, container.domain));
  if (sc.intruder.mode == IntruderMode::free_flight) {
    write_file_atomically((out / "in.intrude").string(), free_flight_script(sc, bed.surface_z_m, o.v0_m_s));
  } else {
    write_file_atomically((out / "in.intrude").string(), input_script(sc, bed.surface_z_m, o.v0_m_s, true));
  }
}

}  // namespace intrude
