#include "protocol/impact.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "contact/effective_pair.hpp"
#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/law_table.hpp"
#include "contact/materials.hpp"
#include "core/error.hpp"
#include "engine/engine.hpp"

namespace intrude {

namespace {

constexpr double default_steps_per_contact = 200.0;

struct Setup {
  Particles particles;
  std::vector<Body> bodies;
  Domain domain;
};

Setup make_setup(const ImpactSpec& spec) {
  Setup s;
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t k = 0; k < spec.spheres.size(); ++k) {
    const auto& sp = spec.spheres[k];
    s.particles.add({sp.position, sp.velocity, sp.angular_velocity, sp.radius, sp.density,
                     static_cast<std::uint8_t>(k)});
    lo = {std::min(lo.x, sp.position.x - 4 * sp.radius), std::min(lo.y, sp.position.y - 4 * sp.radius),
          std::min(lo.z, sp.position.z - 4 * sp.radius)};
    hi = {std::max(hi.x, sp.position.x + 4 * sp.radius), std::max(hi.y, sp.position.y + 4 * sp.radius),
          std::max(hi.z, sp.position.z + 4 * sp.radius)};
  }
  if (spec.plane) s.bodies.push_back(Body::plane(spec.plane->point, spec.plane->normal));
  s.domain = {lo, hi, {false, false, false}};
  return s;
}

template <class Law>
LawTable<Law> make_laws(const ImpactSpec& spec);

template <>
LawTable<HertzMindlinLaw> make_laws(const ImpactSpec& spec) {
  const auto& c = spec.contact;
  const MindlinOptions options{c.restitution, c.friction, c.tangential_damping_ratio, c.no_attraction};
  LawTable<HertzMindlinLaw> t;
  t.n_materials = spec.spheres.size();
  t.n_bodies = spec.plane ? 1 : 0;
  for (const auto& a : spec.spheres) {
    for (const auto& b : spec.spheres) t.grain_grain.push_back(make_hertz_mindlin(*a.material, b.material, options));
  }
  for (const auto& a : spec.spheres) {
    if (spec.plane) t.grain_body.push_back(make_hertz_mindlin(*a.material, spec.plane->material, options));
  }
  return t;
}

template <>
LawTable<HertzHistoryLaw> make_laws(const ImpactSpec& spec) {
  const auto& c = spec.contact;
  const HertzHistoryLaw law{c.kn, c.kt, c.gamma_n, c.gamma_t, c.friction, c.no_attraction};
  // Each sphere is its own material (for hertz-mindlin); here they all share one law.
  LawTable<HertzHistoryLaw> t;
  t.n_materials = spec.spheres.size();
  t.n_bodies = spec.plane ? 1 : 0;
  t.grain_grain.assign(t.n_materials * t.n_materials, law);
  t.grain_body.assign(t.n_materials * t.n_bodies, law);
  return t;
}

// A contact the bodies may make, if they keep their initial velocities.
struct PotentialContact {
  double contact_time;   // undamped Hertz t_c at the relative speed
  double time_to_touch;  // infinite if they never meet
};

// Straight-line time until |d + v t| = reach, or infinity if the bodies pass each other.
double time_to_touch(const Vec3& d, const Vec3& v, double reach) {
  const double a = norm2(v), b = dot(d, v), c = norm2(d) - reach * reach;
  if (a == 0.0 || b >= 0.0) return INFINITY;
  if (c <= 0.0) return 0.0;
  const double discriminant = b * b - a * c;
  if (discriminant < 0.0) return INFINITY;
  return (-b - std::sqrt(discriminant)) / a;
}

template <class Law>
std::vector<PotentialContact> potential_contacts(const ImpactSpec& spec, const LawTable<Law>& laws,
                                                 const Particles& p) {
  std::vector<PotentialContact> out;
  auto add = [&](double kn, double r_eff, double m_eff, const Vec3& v_rel, double touch_time) {
    const double speed = norm(v_rel);
    out.push_back({speed > 0.0 ? hertz_contact_time(kn, r_eff, m_eff, speed) : INFINITY, touch_time});
  };
  const std::size_t n = spec.spheres.size();
  for (std::size_t a = 0; a < n; ++a) {
    const auto& sa = spec.spheres[a];
    for (std::size_t b = a + 1; b < n; ++b) {
      const auto& sb = spec.spheres[b];
      const Vec3 d = sa.position - sb.position;
      if (norm(d) < sa.radius + sb.radius) {
        throw InputError("sphere[" + std::to_string(b) + "].position", "overlaps sphere[" + std::to_string(a) + "]",
                         "the spheres must not overlap at the start");
      }
      const Vec3 v = sa.velocity - sb.velocity;
      add(laws.between(static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b)).kn,
          effective_radius(p.radius[a], p.radius[b]), effective_mass(p.mass[a], p.mass[b]),
          v, time_to_touch(d, v, sa.radius + sb.radius));
    }
    if (spec.plane) {
      const double gap = dot(sa.position - spec.plane->point, spec.plane->normal) - sa.radius;
      if (gap < 0.0) {
        throw InputError("sphere[" + std::to_string(a) + "].position", "overlaps the plane",
                         "the sphere must not overlap the plane at the start");
      }
      const double approach = -dot(sa.velocity, spec.plane->normal);
      add(laws.with_body(static_cast<std::uint8_t>(a), 0).kn, p.radius[a], p.mass[a], sa.velocity,
          approach > 0.0 ? gap / approach : INFINITY);
    }
  }
  return out;
}

// The time step (the spec's, or t_c / default_steps_per_contact, at most t_c/10) and how many
// steps to run at most, from the potential contacts' contact times and times to touch.
struct ImpactTiming {
  double dt, t_c;
  std::uint64_t max_steps;
};

template <class Law>
ImpactTiming impact_timing(const ImpactSpec& spec, const LawTable<Law>& laws, const Particles& particles) {
  double t_c = INFINITY, first_touch = INFINITY, last_touch = 0.0;
  for (const auto& c : potential_contacts(spec, laws, particles)) {
    t_c = std::min(t_c, c.contact_time);
    if (std::isfinite(c.time_to_touch)) {
      first_touch = std::min(first_touch, c.time_to_touch);
      last_touch = std::max(last_touch, c.time_to_touch);
    }
  }
  if (!std::isfinite(first_touch) || !std::isfinite(t_c)) {
    throw InputError("sphere[0].velocity", fmt::format("[{:g}, {:g}, {:g}]", spec.spheres[0].velocity.x,
                                                       spec.spheres[0].velocity.y, spec.spheres[0].velocity.z),
                     "the bodies never meet: give them an approach velocity");
  }
  const double dt = spec.timestep_s.value_or(t_c / default_steps_per_contact);
  if (dt > t_c / 10.0) {
    throw InputError("timestep", fmt::format("{:g}", dt),
                     fmt::format("must be <= t_c/10 = {:g} s (Hertz contact time {:g} s at the impact speed)", t_c / 10.0, t_c));
  }
  const auto max_steps = static_cast<std::uint64_t>(std::ceil(spec.duration_s ? *spec.duration_s / dt : (last_touch + 100.0 * t_c) / dt));
  return {dt, t_c, max_steps};
}

// The primary contact of an impact (the two spheres, or sphere 0 and the plane) as the engine
// holds it: its normal and overlap, the relative velocity, and its normal force now.
template <class Law>
class PrimaryContact {
 public:
  PrimaryContact(const ImpactSpec& spec, const Engine<Law>& engine) : spec_(spec), engine_(engine), pair_(spec.spheres.size() == 2) {}
  std::pair<Vec3, double> normal_and_overlap() const {
    const auto [x0, v0] = state(0);
    if (pair_) {
      const auto [x1, v1] = state(1);
      const Vec3 d = x0 - x1;
      const double r = norm(d);
      return std::pair{d * (1.0 / r), spec_.spheres[0].radius + spec_.spheres[1].radius - r};
    }
    return std::pair{spec_.plane->normal, spec_.spheres[0].radius - dot(x0 - spec_.plane->point, spec_.plane->normal)};
  }
  Vec3 relative_velocity() const {
    const Vec3 v0 = state(0).second;
    return pair_ ? v0 - state(1).second : v0;
  }
  double normal_force(double dt) const {
    double force = 0.0;
    engine_.for_each_contact([&](const ContactRecord<Law>& c) {
      const auto& p = engine_.particles();
      const bool is_primary = pair_ ? c.other.is_grain() : (c.other.is_body(0) && p.id[c.i] == 0);
      if (!is_primary) return;
      auto history = c.history;
      const Law& law = c.other.is_grain() ? engine_.laws().between(p.material[c.i], p.material[c.other.index()])
                                    : engine_.laws().with_body(p.material[c.i], 0);
      force = law.evaluate(c.kinematics, dt, history).normal;
    });
    return force;
  }

 private:
  std::pair<Vec3, Vec3> state(GrainId g) const {
    const std::size_t i = engine_.particles().index_of(g);
    return {engine_.particles().position(i), engine_.particles().velocity(i)};
  }
  const ImpactSpec& spec_;
  const Engine<Law>& engine_;
  bool pair_;
};

// Normal and tangential restitution of the relative velocity at the centres about the normal
// at first touch.
void set_restitutions(ImpactResult& result, const Vec3& v_before, const Vec3& v_after, const Vec3& touch_normal) {
  const double vn_before = dot(v_before, touch_normal);
  if (vn_before != 0.0) result.normal_restitution = -dot(v_after, touch_normal) / vn_before;
  const Vec3 vt_before = v_before - touch_normal * vn_before;
  const double vt_mag = norm(vt_before);
  if (vt_mag > 1e-12 * norm(v_before)) {
    const Vec3 vt_after = v_after - touch_normal * dot(v_after, touch_normal);
    result.tangential_restitution = dot(vt_after, vt_before) / (vt_mag * vt_mag);
  }
}

template <class Law>
ImpactResult simulate(const ImpactSpec& spec) {
  Setup setup = make_setup(spec);
  LawTable<Law> laws = make_laws<Law>(spec);
  const ImpactTiming timing = impact_timing(spec, laws, setup.particles);
  const double dt = timing.dt;
  EngineSettings settings;
  settings.timestep_s = dt;
  settings.gravity = {};
  settings.threads = 1;
  settings.skin_m = 0.1 * spec.spheres[0].radius;
  Engine<Law> engine(std::move(setup.particles), setup.domain, std::move(setup.bodies), std::move(laws), settings);
  const PrimaryContact<Law> primary(spec, engine);

  ImpactResult result;
  result.timestep_s = dt;
  result.contact_time_estimate_s = timing.t_c;
  const Vec3 v_before = primary.relative_velocity();
  Vec3 touch_normal;
  double overlap_prev = primary.normal_and_overlap().second;
  double touch_start = overlap_prev >= 0.0 ? 0.0 : NAN;
  bool touched = overlap_prev > 0.0, ended = false;
  if (overlap_prev >= 0.0) touch_normal = primary.normal_and_overlap().first;
  for (std::uint64_t s = 0; s < timing.max_steps; ++s) {
    engine.step();
    const auto [normal, overlap] = primary.normal_and_overlap();
    const double t = engine.time();
    if (overlap > 0.0 && overlap_prev <= 0.0 && !touched) {
      touch_start = t - dt * overlap / (overlap - overlap_prev);
      touch_normal = normal;
      touched = true;
    }
    if (touched && !ended) {
      result.max_overlap_m = std::max(result.max_overlap_m, overlap);
      if (overlap > 0.0) result.max_normal_force_N = std::max(result.max_normal_force_N, primary.normal_force(dt));
      if (overlap <= 0.0 && overlap_prev > 0.0) {
        result.contact_duration_s = t - dt * (-overlap) / (overlap_prev - overlap) - touch_start;
        ended = true;
      }
    }
    overlap_prev = overlap;
    result.steps = engine.step_count();
    if (ended && !spec.duration_s) {
      bool any_contact = false;
      engine.for_each_contact([&](const ContactRecord<Law>&) { any_contact = true; });
      if (!any_contact) break;
    }
  }
  if (touched && ended) set_restitutions(result, v_before, primary.relative_velocity(), touch_normal);
  else if (touched) result.contact_duration_s = engine.time() - touch_start;
  for (GrainId g = 0; g < spec.spheres.size(); ++g) {
    const std::size_t i = engine.particles().index_of(g);
    result.spheres.push_back({engine.particles().velocity(i), engine.particles().angular_velocity(i)});
  }
  return result;
}

}  // namespace

ImpactResult run_impact(const ImpactSpec& spec) {
  if (spec.contact.law == ContactLawKind::hertz_mindlin) return simulate<HertzMindlinLaw>(spec);
  return simulate<HertzHistoryLaw>(spec);
}

}  // namespace intrude
