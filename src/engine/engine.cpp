#include "engine/engine.hpp"

#include <omp.h>

#include <fmt/format.h>

#include <cmath>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "engine/timestep.hpp"

namespace intrude {

template <class Law>
Engine<Law>::Engine(Particles particles, Domain domain, std::vector<Body> bodies, LawTable<Law> laws,
                    EngineSettings settings)
    : particles_(std::move(particles)),
      domain_(domain),
      bodies_(std::move(bodies)),
      laws_(std::move(laws)),
      settings_(settings) {
  if (settings_.threads <= 0) settings_.threads = omp_get_max_threads();
  if (settings_.max_impact_speed_m_s > 0.0 && particles_.size() > 0) {
    const double t_c = shortest_contact_time(particles_, laws_, settings_.max_impact_speed_m_s);
    if (settings_.timestep_s > t_c / 10.0) {
      throw InputError("timestep", fmt::format("{:g}", settings_.timestep_s),
                       fmt::format("must be <= t_c/10 = {:g} s (Hertz contact time {:g} s of the smallest grains at "
                                   "{:g} m/s)", t_c / 10.0, t_c, settings_.max_impact_speed_m_s));
    }
  }
  for (double r : particles_.radius) max_radius_ = std::max(max_radius_, r);
  body_loads_.assign(bodies_.size(), BodyLoad{});
}

template <class Law>
void Engine<Law>::rebuild_lists() {
  if (lists_valid_) memory_.remember(particles_, lists_, pair_history_, body_history_);
  // A grain added after construction may be larger than any before.
  for (double r : particles_.radius) max_radius_ = std::max(max_radius_, r);
  rebuild_neighbor_lists(particles_, domain_, bodies_, {settings_.skin_m, max_radius_}, lists_);
  if (lists_valid_ || memory_pending_) {
    memory_.restore(particles_, lists_, pair_history_, body_history_);
    memory_pending_ = false;
  } else {
    pair_history_.assign(lists_.pair_other.size(), History{});
    body_history_.assign(lists_.body_index.size(), History{});
  }
  // One byte per entry says whether its history holds anything, so the force loop reads the
  // (much larger) history only for contacts.
  pair_touching_.resize(pair_history_.size());
  for (std::size_t k = 0; k < pair_history_.size(); ++k) pair_touching_[k] = pair_history_[k].active() ? 1 : 0;
  slab_loads_.assign(lists_.n_slabs, std::vector<BodyLoad>(bodies_.size()));
  slab_deep_.assign(lists_.n_slabs, 0);
  lists_valid_ = true;
  ++rebuilds_;
}

template <class Law>
ContactKinematics Engine<Law>::pair_kinematics(std::uint32_t i, std::uint32_t j, const Vec3& d, double r) const {
  const Particles& p = particles_;
  const double ri = p.radius[i], rj = p.radius[j];
  const double radius_sum = ri + rj;
  return {d * (1.0 / r),
          radius_sum - r,
          p.velocity(i) - p.velocity(j),
          p.angular_velocity(i) * ri + p.angular_velocity(j) * rj,
          ri * rj / radius_sum,
          p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j])};
}

template <class Law>
ContactKinematics Engine<Law>::body_kinematics(std::uint32_t i, const Body& b, const SurfacePoint& s) const {
  const Particles& p = particles_;
  return {s.normal,
          p.radius[i] - s.distance,
          p.velocity(i) - b.surface_velocity(s.point),
          p.angular_velocity(i) * p.radius[i],
          p.radius[i],
          p.mass[i]};
}

template <class Law>
void Engine<Law>::force_slab(int slab, std::vector<BodyLoad>& slab_loads, std::uint8_t& deep) {
  // Raw restrict pointers: the arrays never alias, and saying so keeps them in registers.
  Particles& p = particles_;
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict wx = p.wx.data();
  const double* __restrict wy = p.wy.data();
  const double* __restrict wz = p.wz.data();
  const double* __restrict radius = p.radius.data();
  const double* __restrict mass = p.mass.data();
  const std::uint8_t* __restrict material = p.material.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict fz = p.fz.data();
  double* __restrict tx = p.tx.data();
  double* __restrict ty = p.ty.data();
  double* __restrict tz = p.tz.data();
  const std::uint32_t* __restrict offsets = lists_.pair_offsets.data();
  const std::uint32_t* __restrict other = lists_.pair_other.data();
  const std::uint32_t* __restrict body_offsets = lists_.body_offsets.data();
  const std::uint16_t* __restrict body_index = lists_.body_index.data();
  History* __restrict history = pair_history_.data();
  std::uint8_t* __restrict touching = pair_touching_.data();
  History* __restrict body_history = body_history_.data();
  const double dt = settings_.timestep_s;
  // One grain material is the common case: then the law is a loop constant.
  const bool one_material = laws_.n_materials == 1;
  const Law& only_law = laws_.grain_grain.front();
  // Minimum image without branches: the correction vanishes along non-periodic axes.
  const Vec3 l = domain_.length();
  const double lx = domain_.periodic[0] ? l.x : 0.0, inv_lx = domain_.periodic[0] ? 1.0 / l.x : 0.0;
  const double ly = domain_.periodic[1] ? l.y : 0.0, inv_ly = domain_.periodic[1] ? 1.0 / l.y : 0.0;
  const double lz = domain_.periodic[2] ? l.z : 0.0, inv_lz = domain_.periodic[2] ? 1.0 / l.z : 0.0;
  // Overlap guard: a pair is too deep when r < (1 - f) (r_i + r_j), a grain on a body when
  // its distance < (1 - 2 f) r_i; with the guard off neither can hold.
  const double f_deep = settings_.max_overlap_fraction;
  const double deep_pair = f_deep > 0.0 ? (1.0 - f_deep) * (1.0 - f_deep) : 0.0;
  const double deep_body = f_deep > 0.0 ? 1.0 - 2.0 * f_deep : -INFINITY;
  unsigned too_deep = 0;

  for (auto& load : slab_loads) load = BodyLoad{};
  const std::uint32_t begin = lists_.slab_begin[slab], end = lists_.slab_begin[slab + 1];
  for (std::uint32_t i = begin; i < end; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], ri = radius[i], mi = mass[i];
    const Vec3 vi{vx[i], vy[i], vz[i]};
    const Vec3 spin_i{wx[i] * ri, wy[i] * ri, wz[i] * ri};
    Vec3 force_i, torque_i;
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      const std::uint32_t j = other[k];
      double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
      dx -= lx * std::rint(dx * inv_lx);
      dy -= ly * std::rint(dy * inv_ly);
      dz -= lz * std::rint(dz * inv_lz);
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double rj = radius[j];
      const double radius_sum = ri + rj;
      const double radius_sum2 = radius_sum * radius_sum;
      if (rsq >= radius_sum2) {
        if (touching[k]) {
          history[k] = History{};
          touching[k] = 0;
        }
        continue;
      }
      touching[k] = 1;
      too_deep |= static_cast<unsigned>(rsq < deep_pair * radius_sum2);
      const double r = std::sqrt(rsq);
      const double inv_r = 1.0 / r;
      const double mj = mass[j];
      const Vec3 n{dx * inv_r, dy * inv_r, dz * inv_r};
      const ContactKinematics c{n,
                                radius_sum - r,
                                {vi.x - vx[j], vi.y - vy[j], vi.z - vz[j]},
                                {spin_i.x + wx[j] * rj, spin_i.y + wy[j] * rj, spin_i.z + wz[j] * rj},
                                ri * rj / radius_sum,
                                mi * mj / (mi + mj)};
      const Law& law = one_material ? only_law : laws_.between(material[i], material[j]);
      const ContactForce f = law.evaluate(c, dt, history[k]);
      const Vec3 n_cross_ft = cross(n, f.tangential);
      force_i += f.on_i;
      torque_i -= n_cross_ft * ri;
      fx[j] -= f.on_i.x; fy[j] -= f.on_i.y; fz[j] -= f.on_i.z;
      tx[j] -= rj * n_cross_ft.x; ty[j] -= rj * n_cross_ft.y; tz[j] -= rj * n_cross_ft.z;
    }
    for (std::uint32_t k = body_offsets[i]; k < body_offsets[i + 1]; ++k) {
      const std::uint16_t b = body_index[k];
      const Body& body = bodies_[b];
      const SurfacePoint s = body.closest({xi, yi, zi});
      if (s.distance >= ri) {
        if (body_history[k].active()) body_history[k] = History{};
        continue;
      }
      too_deep |= static_cast<unsigned>(s.distance < deep_body * ri);
      const ContactForce f = laws_.with_body(material[i], b).evaluate(body_kinematics(i, body, s), dt, body_history[k]);
      force_i += f.on_i;
      torque_i -= cross(s.normal, f.tangential) * ri;
      BodyLoad& load = slab_loads[b];
      load.force -= f.on_i;
      load.torque -= cross(s.point - body.origin, f.on_i);
      ++load.contacts;
    }
    fx[i] += force_i.x; fy[i] += force_i.y; fz[i] += force_i.z;
    tx[i] += torque_i.x; ty[i] += torque_i.y; tz[i] += torque_i.z;
  }
  deep = too_deep != 0 ? 1 : 0;
}

template <class Law>
bool Engine<Law>::use_threads() const {
  // Below a few thousand grains a parallel region costs more than it saves.
  return settings_.threads > 1 && particles_.size() > 2048;
}

template <class Law>
void Engine<Law>::accumulate_forces() {
  // Orphaned work-sharing loops: inside a parallel region they split among its threads,
  // outside one they run serially.
  Particles& p = particles_;
  const std::size_t n = p.size();
  const Vec3 g = settings_.gravity;
  const int n_slabs = lists_.n_slabs;
#pragma omp for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    p.fx[i] = p.mass[i] * g.x; p.fy[i] = p.mass[i] * g.y; p.fz[i] = p.mass[i] * g.z;
    p.tx[i] = 0.0; p.ty[i] = 0.0; p.tz[i] = 0.0;
  }
  for (int colour = 0; colour < 2; ++colour) {
#pragma omp for schedule(dynamic, 1)
    for (int s = colour; s < n_slabs; s += 2) force_slab(s, slab_loads_[s], slab_deep_[static_cast<std::size_t>(s)]);
  }
}

template <class Law>
void Engine<Law>::compute_forces() {
  const bool stale = drift_known_ ? drift_stale_ : neighbor_lists_stale(particles_, bodies_, lists_, settings_.skin_m);
  drift_known_ = false;
  if (!lists_valid_ || stale) rebuild_lists();
  if (use_threads()) {
#pragma omp parallel num_threads(settings_.threads)
    accumulate_forces();
  } else {
    accumulate_forces();
  }
  for (auto& load : body_loads_) load = BodyLoad{};
  for (const auto& slab : slab_loads_) {
    for (std::size_t b = 0; b < bodies_.size(); ++b) {
      body_loads_[b].force += slab[b].force;
      body_loads_[b].torque += slab[b].torque;
      body_loads_[b].contacts += slab[b].contacts;
    }
  }
  forces_valid_ = true;
  for (std::uint8_t deep : slab_deep_) {
    if (deep) report_deep_overlap();
  }
}

template <class Law>
bool Engine<Law>::kick(double half_dt, bool check) {
  Particles& p = particles_;
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict wx = p.wx.data();
  double* __restrict wy = p.wy.data();
  double* __restrict wz = p.wz.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict fz = p.fz.data();
  const double* __restrict tx = p.tx.data();
  const double* __restrict ty = p.ty.data();
  const double* __restrict tz = p.tz.data();
  const double* __restrict inv_mass = p.inv_mass.data();
  const double* __restrict inv_inertia = p.inv_inertia.data();
  // A NaN or Inf anywhere makes the sum of squares non-finite.
  const double bad = for_ranges(p.size(), [=](std::size_t begin, std::size_t end) {
    double sum = 0.0;
#pragma omp simd reduction(+ : sum)
    for (std::size_t i = begin; i < end; ++i) {
      const double a = half_dt * inv_mass[i];
      vx[i] += a * fx[i]; vy[i] += a * fy[i]; vz[i] += a * fz[i];
      const double b = half_dt * inv_inertia[i];
      wx[i] += b * tx[i]; wy[i] += b * ty[i]; wz[i] += b * tz[i];
      sum += (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]) + (wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]);
    }
    return std::isfinite(sum) ? 0.0 : INFINITY;
  });
  return !check || bad == 0.0;
}

template <class Law>
bool Engine<Law>::drift(double dt) {
  Particles& p = particles_;
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict z = p.z.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  // The skin criterion rides along: the largest displacement since the last list build.
  const bool have_origin = lists_valid_ && lists_.x0.size() == p.size();
  const double* __restrict x0 = lists_.x0.data();
  const double* __restrict y0 = lists_.y0.data();
  const double* __restrict z0 = lists_.z0.data();
  // So do the instability guards: finite positions (0 x is 0 only for a finite x) and the
  // container; a grain failing either makes the result infinite.
  const auto& c = settings_.containment;
  const double lox = c.bounded[0] ? c.lo.x : -INFINITY, hix = c.bounded[0] ? c.hi.x : INFINITY;
  const double loy = c.bounded[1] ? c.lo.y : -INFINITY, hiy = c.bounded[1] ? c.hi.y : INFINITY;
  const double loz = c.bounded[2] ? c.lo.z : -INFINITY, hiz = c.bounded[2] ? c.hi.z : INFINITY;
  const double r2 = c.radius > 0.0 ? c.radius * c.radius : INFINITY, cx = c.axis_x, cy = c.axis_y;
  const double max2 = for_ranges(p.size(), [=](std::size_t begin, std::size_t end) {
    double local = 0.0, finite = 0.0;
    unsigned outside = 0;
#pragma omp simd reduction(max : local) reduction(+ : finite) reduction(| : outside)
    for (std::size_t i = begin; i < end; ++i) {
      x[i] += dt * vx[i]; y[i] += dt * vy[i]; z[i] += dt * vz[i];
      if (have_origin) {
        const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
        local = std::max(local, dx * dx + dy * dy + dz * dz);
      }
      finite += 0.0 * (x[i] + y[i] + z[i]);
      const double ax = x[i] - cx, ay = y[i] - cy;
      outside |= static_cast<unsigned>((x[i] < lox) | (x[i] > hix) | (y[i] < loy) | (y[i] > hiy) | (z[i] < loz) |
                                       (z[i] > hiz) | (ax * ax + ay * ay > r2));
    }
    return std::isfinite(finite) && outside == 0 ? local : INFINITY;
  });
  for (Body& b : bodies_) b.origin += b.velocity * dt;
  drift_known_ = have_origin;
  drift_stale_ = max2 > 0.25 * settings_.skin_m * settings_.skin_m ||
                 (have_origin && bodies_moved_past_half_skin(bodies_, lists_, settings_.skin_m));
  return max2 != INFINITY;
}

template <class Law>
template <class RangeFunction>
double Engine<Law>::for_ranges(std::size_t n, RangeFunction&& f) {
  if (!use_threads()) return f(0, n);
  double result = 0.0;
#pragma omp parallel num_threads(settings_.threads) reduction(max : result)
  {
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t count = static_cast<std::size_t>(omp_get_num_threads());
    result = f(n * t / count, n * (t + 1) / count);
  }
  return result;
}

template <class Law>
void Engine<Law>::step() {
  const double dt = settings_.timestep_s;
  if (!forces_valid_) compute_forces();
  kick(0.5 * dt, false);
  const bool placed = drift(dt);
  ++step_;
  time_ = static_cast<double>(step_) * dt;
  if (!placed) report_bad_grain("position");
  compute_forces();
  if (!kick(0.5 * dt, true)) report_bad_grain("velocity");
}

template <class Law>
void Engine<Law>::fail(const std::string& what) const {
  const std::string hint = settings_.instability_hint.empty() ? "reduce the time step or raise the contact stiffness"
                                                              : settings_.instability_hint;
  throw RunError(fmt::format("unstable at step {} (t = {:.9g} s): {}; hint: {}", step_, time_, what, hint));
}

template <class Law>
void Engine<Law>::report_bad_grain(const char* where) const {
  const Particles& p = particles_;
  const auto& c = settings_.containment;
  // The lowest id among the offending grains, so the message does not depend on the sort.
  std::size_t worst = p.size();
  bool non_finite = false;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool nf = !(std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.z[i]) && std::isfinite(p.vx[i]) &&
                      std::isfinite(p.vy[i]) && std::isfinite(p.vz[i]) && std::isfinite(p.wx[i]) &&
                      std::isfinite(p.wy[i]) && std::isfinite(p.wz[i]));
    const double ax = p.x[i] - c.axis_x, ay = p.y[i] - c.axis_y;
    const bool out = (c.bounded[0] && (p.x[i] < c.lo.x || p.x[i] > c.hi.x)) ||
                     (c.bounded[1] && (p.y[i] < c.lo.y || p.y[i] > c.hi.y)) ||
                     (c.bounded[2] && (p.z[i] < c.lo.z || p.z[i] > c.hi.z)) ||
                     (c.radius > 0.0 && ax * ax + ay * ay > c.radius * c.radius);
    if (!nf && !out) continue;
    // A non-finite grain outranks one that merely left (it is the cause more often).
    if (worst == p.size() || (nf && !non_finite) || (nf == non_finite && p.id[i] < p.id[worst])) {
      worst = i;
      non_finite = nf;
    }
  }
  if (worst == p.size()) fail(fmt::format("a grain's {} check failed but no grain is at fault", where));
  const std::size_t i = worst;
  if (non_finite) {
    fail(fmt::format("grain {} has a non-finite position or velocity (x = ({:g}, {:g}, {:g}) m, v = ({:g}, {:g}, {:g}) m/s, "
                     "w = ({:g}, {:g}, {:g}) rad/s)",
                     p.id[i], p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i]));
  }
  fail(fmt::format("grain {} left the container (centre at ({:.6g}, {:.6g}, {:.6g}) m, speed {:.3g} m/s)", p.id[i], p.x[i],
                   p.y[i], p.z[i], norm(p.velocity(i))));
}

template <class Law>
void Engine<Law>::report_deep_overlap() const {
  const Particles& p = particles_;
  double worst = -1.0;
  GrainId a = 0;
  std::int64_t b = 0;  // grain id, or -1 - body index
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = lists_.pair_offsets[i]; k < lists_.pair_offsets[i + 1]; ++k) {
      const std::uint32_t j = lists_.pair_other[k];
      const double r = norm(domain_.displacement(p.position(i), p.position(j)));
      const double sum = p.radius[i] + p.radius[j];
      const double f = (sum - r) / sum;
      const GrainId lo = std::min(p.id[i], p.id[j]), hi = std::max(p.id[i], p.id[j]);
      if (f > worst || (f == worst && b >= 0 && (lo < a || (lo == a && hi < b)))) {
        worst = f;
        a = lo;
        b = hi;
      }
    }
    for (std::uint32_t k = lists_.body_offsets[i]; k < lists_.body_offsets[i + 1]; ++k) {
      const SurfacePoint s = bodies_[lists_.body_index[k]].closest(p.position(i));
      const double f = (p.radius[i] - s.distance) / (2.0 * p.radius[i]);
      if (f > worst) {
        worst = f;
        a = p.id[i];
        b = -1 - static_cast<std::int64_t>(lists_.body_index[k]);
      }
    }
  }
  const double limit = 100.0 * settings_.max_overlap_fraction;
  if (b >= 0) {
    fail(fmt::format("grains {} and {} overlap by {:.3g}% of their mean diameter (limit {:g}%)", a, b, 100.0 * worst, limit));
  }
  fail(fmt::format("grain {} overlaps body {} by {:.3g}% of its diameter (limit {:g}%)", a, -1 - b, 100.0 * worst, limit));
}

template <class Law>
void Engine<Law>::run(std::uint64_t n_steps, std::span<const ProbeSchedule> probes) {
  for (std::uint64_t s = 0; s < n_steps; ++s) {
    step();
    for (const auto& schedule : probes) {
      if (schedule.every > 0 && step_ % schedule.every == 0) schedule.probe->sample(view());
    }
  }
}

template <class Law>
SavedContacts<typename Law::History> Engine<Law>::saved_contacts() const {
  SavedContacts<History> out;
  if (!lists_valid_) return out;
  const Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = lists_.pair_offsets[i]; k < lists_.pair_offsets[i + 1]; ++k) {
      if (!pair_history_[k].active()) continue;
      const GrainId a = p.id[i], b = p.id[lists_.pair_other[k]];
      out.pair_low.push_back(std::min(a, b));
      out.pair_high.push_back(std::max(a, b));
      out.pair_history.push_back(a < b ? pair_history_[k] : pair_history_[k].reversed());
    }
    for (std::uint32_t k = lists_.body_offsets[i]; k < lists_.body_offsets[i + 1]; ++k) {
      if (!body_history_[k].active()) continue;
      out.body_grain.push_back(p.id[i]);
      out.body_index.push_back(lists_.body_index[k]);
      out.body_history.push_back(body_history_[k]);
    }
  }
  return out;
}

template <class Law>
void Engine<Law>::restore(const SavedContacts<History>& contacts, std::uint64_t step) {
  GrainId max_id = 0;
  for (GrainId g : particles_.id) max_id = std::max(max_id, g);
  memory_.assign(particles_.size() == 0 ? 0 : static_cast<std::size_t>(max_id) + 1, contacts);
  memory_pending_ = true;
  lists_valid_ = false;
  drift_known_ = false;
  step_ = step;
  time_ = static_cast<double>(step_) * settings_.timestep_s;
  // The saved forces are those of the saved state (see engine.hpp): kept, not re-evaluated.
  rebuild_lists();
  forces_valid_ = true;
}

template class Engine<HertzHistoryLaw>;
template class Engine<HertzMindlinLaw>;

}  // namespace intrude
