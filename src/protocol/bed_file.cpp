#include "protocol/bed_file.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "io/lammps_data.hpp"
#include "protocol/laws.hpp"

namespace intrude {

Particles read_bed_file(const Scenario& s, const Container& container) {
  const std::string key = "preparation.bed_file";
  const PreparationSpec& prep = s.preparation;
  if (s.container.shape != ContainerShape::box || !s.container.periodic) {
    throw InputError(key, prep.bed_file, "needs a box container with periodic sides (container.shape = \"box\", sides = \"periodic\")");
  }
  LammpsBed bed;
  try {
    bed = read_lammps_data(prep.bed_file);
  } catch (const InputError& e) {
    throw InputError(key, prep.bed_file, "cannot be read as a LAMMPS data file: " + e.allowed());
  }
  if (prep.replicate_x > 1 || prep.replicate_y > 1) bed = replicate(bed, prep.replicate_x, prep.replicate_y);
  const Vec3 file = bed.domain.length();
  const Domain& d = container.domain;
  const Vec3 box = d.length();
  const auto matches = [](double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(std::fabs(a), std::fabs(b)); };
  if (!matches(file.x, box.x) || !matches(file.y, box.y)) {
    throw InputError(key, prep.bed_file,
                     fmt::format("holds a {:.9g} x {:.9g} m box (after replicate); set container.length_x = {:.17g} and "
                                 "container.length_y = {:.17g} (now {:g} x {:g})",
                                 file.x, file.y, file.x, file.y, box.x, box.y));
  }
  Particles grains;
  for (GrainInit g : bed.grains) {
    g.position.x += d.lo.x - bed.domain.lo.x;
    g.position.y += d.lo.y - bed.domain.lo.y;
    if (g.material != 0) {
      throw InputError(key, prep.bed_file, fmt::format("has atom type {}; only one grain type (1) is supported", g.material + 1));
    }
    // A settled grain presses into the floor a little (up to the overlap the run accepts).
    if (!(g.position.z - g.radius >= -s.run.max_overlap * 2.0 * g.radius) || g.position.z + g.radius > d.hi.z) {
      throw InputError(key, prep.bed_file,
                       fmt::format("has a grain at z = {:g} m, outside the container's [0, {:g}] m", g.position.z, d.hi.z));
    }
    grains.add(g);
  }
  if (grains.size() == 0) throw InputError(key, prep.bed_file, "holds no grains");
  return grains;
}

template <class Law>
SettledBed<Law> bed_from_file(const Scenario& s, const Container& container, std::vector<Body> bodies) {
  const std::size_t n_bodies = bodies.size();
  Engine<Law> engine(read_bed_file(s, container), container.domain, std::move(bodies), grain_laws<Law>(s, n_bodies),
                     engine_settings(s, container));
  engine.compute_forces();
  const BedProfile profile = measure_bed(engine.particles(), cross_section_m2(s.container), s.grains.diameter_m);
  const double rms = rms_speed_m_s(engine.particles());
  return {std::move(engine), profile, rms, 0.0, 0.0, {}};
}

template SettledBed<HertzHistoryLaw> bed_from_file(const Scenario&, const Container&, std::vector<Body>);
template SettledBed<HertzMindlinLaw> bed_from_file(const Scenario&, const Container&, std::vector<Body>);

}  // namespace intrude
