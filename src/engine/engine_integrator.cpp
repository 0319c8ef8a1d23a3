// The integrator: velocity Verlet with rotation, the carried half kick, the drift and its
// travel bound, the step and the run.
#include "engine/engine.hpp"

#include <omp.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "core/error.hpp"
#include "core/release_storage.hpp"
#include "engine/batch_motion.hpp"
#include "engine/body_lists.hpp"
#include "engine/screen_pairs.hpp"
#include "engine/timestep.hpp"
#include "engine/transpose8.hpp"

namespace intrude {

namespace {

// Grains [begin, end)'s velocities as three columns (at most kIntegrateBlock grains).
void velocity_columns(const GrainMotion* __restrict motion, std::size_t begin, std::size_t end, double* __restrict vx,
                      double* __restrict vy, double* __restrict vz) {
  std::size_t i = begin;
#ifdef INTRUDE_TRANSPOSE8_AVX512
  for (; i + 8 <= end; i += 8) {
    __m512d record[8], column[8];
    for (int r = 0; r < 8; ++r) record[r] = _mm512_load_pd(&motion[i + static_cast<std::size_t>(r)].vx);
    transpose8(record, column);
    _mm512_storeu_pd(vx + (i - begin), column[0]);
    _mm512_storeu_pd(vy + (i - begin), column[1]);
    _mm512_storeu_pd(vz + (i - begin), column[2]);
  }
#endif
  for (; i < end; ++i) {
    vx[i - begin] = motion[i].vx; vy[i - begin] = motion[i].vy; vz[i - begin] = motion[i].vz;
  }
}

}  // namespace

template <class Law>
template <class F>
void Engine<Law>::for_grains_of_thread(int thread, int team, F&& f) const {
  if (!decomposition_.split) {
    const auto [begin, end] = thread_grains(thread, team);
    f(begin, end);
    return;
  }
  for (const auto& [begin, end] : decomposition_.thread_ranges[static_cast<std::size_t>(thread)]) f(begin, end);
}

template <class Law>
void Engine<Law>::complete_kick() {
  if (!step_state_.kick_pending) return;
  step_state_.kick_pending = false;
  const int team = team_size();
  thread_bad_kick_.assign(static_cast<std::size_t>(team), 0);
  if (decomposition_.split) share_own_grains(team);
#pragma omp parallel num_threads(team) if (team > 1)
  {
    const int t = omp_get_thread_num();
    bool finite = true;
    for_grains_of_thread(t, team, [&](std::size_t begin, std::size_t end) {
      finite &= kick_range(0.5 * settings_.timestep_s, begin, end, {.check = true});
    });
    thread_bad_kick_[static_cast<std::size_t>(t)] = finite ? 0 : 1;
  }
  double bad_kick = 0.0;
  for (std::uint8_t bad : thread_bad_kick_) bad_kick = std::max(bad_kick, bad ? 1.0 : 0.0);
  // Decomposed, every rank must know, as the report is a collective.
  if (decomposition_.split) decomposition_.exchange->max_in_place(std::span<double>(&bad_kick, 1));
  if (bad_kick > 0.0) report_bad_grain("velocity");
}

template <class Law>
bool Engine<Law>::kick_range(double half_dt, std::size_t begin, std::size_t end, KickPass pass) {
  Particles& p = particles_;
  GrainMotion* __restrict motion = p.motion.data();
  const GrainLoad* __restrict load = p.load.data();
  const double* __restrict inv_mass = p.inv_mass.data();
  const double* __restrict inv_inertia = p.inv_inertia.data();
  // The pending half kick is applied as before, one kick after the other, so the velocities
  // are the same to the bit as with a pass of its own. A NaN or Inf anywhere makes the sum of
  // squares non-finite; checked after both kicks (a velocity that is finite after the two was
  // finite after the first, as both add the same finite a F).
  const int kicks = pass.twice ? 2 : 1;
  std::size_t i = begin;
  double sum = 0.0;
  // A resting grain is not kicked: its velocity stays zero (engine/rest_zones.hpp).
  const std::uint8_t* __restrict rest = resting_.empty() ? nullptr : resting_.data();
#ifdef INTRUDE_TRANSPOSE8_AVX512
  // A grain's motion record and load record line up field by field (v, w against F, T): one
  // multiply by (a, a, a, b, b, b) and one add, the radius and mass lanes left as they are.
  constexpr __mmask8 kVelocityLanes = 0x3f, kSpinLanes = 0x38;
  __m512d sum8 = _mm512_setzero_pd();
  for (; i < end; ++i) {
    if (rest != nullptr && rest[i]) continue;
    const __m512d scale = _mm512_mask_mov_pd(_mm512_set1_pd(half_dt * inv_mass[i]), kSpinLanes, _mm512_set1_pd(half_dt * inv_inertia[i]));
    const __m512d f = _mm512_load_pd(&load[i].fx);
    __m512d v = _mm512_load_pd(&motion[i].vx);
    for (int k = 0; k < kicks; ++k) v = _mm512_mask_add_pd(v, kVelocityLanes, v, _mm512_mul_pd(scale, f));
    _mm512_store_pd(&motion[i].vx, v);
    if (pass.check) sum8 = _mm512_mask_add_pd(sum8, kVelocityLanes, sum8, _mm512_mul_pd(v, v));
  }
  alignas(64) double lanes[8];
  _mm512_store_pd(lanes, sum8);
  for (double l : lanes) sum += l;
#endif
  for (; i < end; ++i) {
    if (rest != nullptr && rest[i]) continue;
    const double a = half_dt * inv_mass[i];
    const double b = half_dt * inv_inertia[i];
    const GrainLoad& f = load[i];
    GrainMotion& m = motion[i];
    for (int k = 0; k < kicks; ++k) {
      m.vx += a * f.fx; m.vy += a * f.fy; m.vz += a * f.fz;
      m.wx += b * f.tx; m.wy += b * f.ty; m.wz += b * f.tz;
    }
    if (pass.check) sum += (m.vx * m.vx + m.vy * m.vy + m.vz * m.vz) + (m.wx * m.wx + m.wy * m.wy + m.wz * m.wz);
  }
  return std::isfinite(sum);
}

template <class Law>
double Engine<Law>::drift_range(double dt, std::size_t begin, std::size_t end, double& speed2) {
  Particles& p = particles_;
  // The drift's loop runs over the velocity's columns: the block's, from its motion records
  // (the caller's blocks are at most kIntegrateBlock grains, just kicked, in L1).
  alignas(64) double vx_block[kIntegrateBlock], vy_block[kIntegrateBlock], vz_block[kIntegrateBlock];
  velocity_columns(p.motion.data(), begin, end, vx_block, vy_block, vz_block);
  double* __restrict x = p.x.data() + begin;
  double* __restrict y = p.y.data() + begin;
  double* __restrict z = p.z.data() + begin;
  const double* __restrict vx = vx_block;
  const double* __restrict vy = vy_block;
  const double* __restrict vz = vz_block;
  const std::size_t n = end - begin;
  // The skin criterion rides along: the largest displacement since the last list build.
  const bool have_origin = list_state_.built && lists_.x0.size() == p.size();
  const double* __restrict x0 = lists_.x0.data() + begin;
  const double* __restrict y0 = lists_.y0.data() + begin;
  const double* __restrict z0 = lists_.z0.data() + begin;
  // So do the instability guards: finite positions (0 x is 0 only for a finite x) and the
  // container; a grain failing either makes the result infinite.
  const auto& c = settings_.containment;
  const double lox = c.bounded[0] ? c.lo.x : -INFINITY, hix = c.bounded[0] ? c.hi.x : INFINITY;
  const double loy = c.bounded[1] ? c.lo.y : -INFINITY, hiy = c.bounded[1] ? c.hi.y : INFINITY;
  const double loz = c.bounded[2] ? c.lo.z : -INFINITY, hiz = c.bounded[2] ? c.hi.z : INFINITY;
  const double r2 = c.radius > 0.0 ? c.radius * c.radius : INFINITY, cx = c.axis_x, cy = c.axis_y;
  double local = 0.0, finite = 0.0, fastest = 0.0;
  unsigned outside = 0;
  PositionRadius* __restrict packed = packed_position_.data() + begin;
  const bool have_packed = packed_position_.size() == p.size();
  // The guards of one grain, by masks (no branch, so that the loops vectorise).
  auto guard = [&](std::size_t i, double& finite_sum, unsigned& out) {
    finite_sum += 0.0 * (x[i] + y[i] + z[i]);
    const double ax = x[i] - cx, ay = y[i] - cy;
    out |= static_cast<unsigned>((x[i] < lox) | (x[i] > hix) | (y[i] < loy) | (y[i] > hiy) | (z[i] < loz) |
                                 (z[i] > hiz) | (ax * ax + ay * ay > r2));
  };
  if (have_origin) {
#pragma omp simd reduction(max : local, fastest) reduction(+ : finite) reduction(| : outside)
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += dt * vx[i]; y[i] += dt * vy[i]; z[i] += dt * vz[i];
      const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
      local = std::max(local, dx * dx + dy * dy + dz * dz);
      fastest = std::max(fastest, vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
      guard(i, finite, outside);
    }
  } else {
#pragma omp simd reduction(+ : finite) reduction(| : outside)
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += dt * vx[i]; y[i] += dt * vy[i]; z[i] += dt * vz[i];
      guard(i, finite, outside);
    }
  }
  // The packed records in a loop of their own: their stores are strided, and in the loop
  // above they kept it from vectorising (3 % of the step).
  if (have_packed) {
    for (std::size_t i = 0; i < n; ++i) {
      packed[i].x = x[i]; packed[i].y = y[i]; packed[i].z = z[i];
    }
  }
  speed2 = std::max(speed2, fastest);
  return std::isfinite(finite) && outside == 0 ? local : INFINITY;
}

template <class Law>
void Engine<Law>::step() {
  advance();
  complete_kick();
}

template <class Law>
void Engine<Law>::advance() {
  const double dt = settings_.timestep_s;
  if (!step_state_.forces_current) compute_forces();
  // Two parallel regions per step: the last step's second half kick with this one's first,
  // and the drift; then (after any list rebuild, which is serial) the forces. Each thread
  // works on the same grains throughout.
  const int team = team_size();
  thread_result_.resize(static_cast<std::size_t>(team));
  thread_speed2_.resize(static_cast<std::size_t>(team));
  thread_bad_kick_.assign(static_cast<std::size_t>(team), 0);
  const bool have_origin = list_state_.built && lists_.x0.size() == particles_.size();
  const KickPass kicks{.twice = step_state_.kick_pending, .check = step_state_.kick_pending};
  if (decomposition_.split) share_own_grains(team);
#pragma omp parallel num_threads(team) if (team > 1)
  {
    const int t = omp_get_thread_num();
    // Kick and drift block by block, so the drift finds the kicked velocities in L1.
    double largest = 0.0, speed2 = 0.0;
    bool finite = true;
    const std::uint8_t* rest = resting_.empty() ? nullptr : resting_.data();
    for_grains_of_thread(t, team, [&](std::size_t begin, std::size_t end) {
      for (std::size_t b = begin; b < end; b += kIntegrateBlock) {
        const std::size_t block_end = std::min(end, b + kIntegrateBlock);
        // A block of resting grains: neither kick nor drift would change it (engine/rest_zones.hpp).
        if (rest != nullptr && std::all_of(rest + b, rest + block_end, [](std::uint8_t r) { return r != 0; })) continue;
        finite &= kick_range(0.5 * dt, b, block_end, kicks);
        largest = std::max(largest, drift_range(dt, b, block_end, speed2));
      }
    });
    thread_result_[static_cast<std::size_t>(t)] = largest;
    thread_speed2_[static_cast<std::size_t>(t)] = speed2;
    thread_bad_kick_[static_cast<std::size_t>(t)] = finite ? 0 : 1;
  }
  step_state_.kick_pending = false;
  double max2 = 0.0, speed2 = 0.0, bad_kick = 0.0;
  for (double r : thread_result_) max2 = std::max(max2, r);
  for (double v2 : thread_speed2_) speed2 = std::max(speed2, v2);
  for (std::uint8_t bad : thread_bad_kick_) bad_kick = std::max(bad_kick, bad ? 1.0 : 0.0);
  if (decomposition_.split) {
    // Every rank decides as the one-rank run would: maxima over all grains (exact), then the
    // ghosts at their owners' new positions for the forces.
    double decided[3] = {max2, speed2, bad_kick};
    decomposition_.exchange->max_in_place(decided);
    max2 = decided[0];
    speed2 = decided[1];
    bad_kick = decided[2];
  }
  // The last step's kick failing is reported first, at that step (as if it had run alone).
  if (bad_kick > 0.0) report_bad_grain("velocity");
  if (decomposition_.split && max2 != INFINITY) refresh_ghosts();
  near_travel_m_ += dt * std::sqrt(speed2);
  kick_free_bodies(0.5 * dt);
  move_bodies(dt);
  list_state_.drift.known = have_origin;
  list_state_.drift.grains_moved = max2 > 0.25 * settings_.skin_m * settings_.skin_m;
  list_state_.drift.bodies_moved = have_origin && bodies_moved_past_half_skin(bodies_, lists_, settings_.skin_m);
  ++step_;
  time_ = static_cast<double>(step_) * dt;
  resting_grain_steps_ += resting_count_;
  if (max2 == INFINITY) report_bad_grain("position");

  evaluate_forces();
  kick_free_bodies(0.5 * dt);
  step_state_.kick_pending = true;
}

template <class Law>
void Engine<Law>::drive_body(std::size_t b, BodyPath path, double start_time_s, const Vec3& start_origin) {
  if (body_drives_.size() < bodies_.size()) body_drives_.resize(bodies_.size());
  Body& body = bodies_[b];
  const double t = time_ - start_time_s;
  body.origin = start_origin + path.displacement(t);
  body.velocity = path.velocity(t);
  body.angular_velocity = path.angular_velocity(t);
  body_drives_[b] = {std::move(path), start_time_s, start_origin};
}

// Straight on at the body's velocity, or where its path puts it at the step's end. The path's
// position is its exact integral, not a sum of steps, so rows and checkpoints land on the
// table's positions to rounding.
template <class Law>
void Engine<Law>::move_bodies(double dt) {
  const double end_time = static_cast<double>(step_ + 1) * dt;
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    Body& b = bodies_[k];
    if (k >= body_drives_.size() || body_drives_[k].path.empty()) {
      b.origin += b.velocity * dt;
      continue;
    }
    const BodyDrive& d = body_drives_[k];
    const double t = end_time - d.start_time_s;
    if (b.shape == BodyShape::plate || b.shape == BodyShape::mesh) {
      const Vec3 turn = d.path.angular_velocity(t - 0.5 * dt) * dt;
      if (!(turn == Vec3{})) {
        // Turned, then made orthonormal again, so that rounding does not accumulate over steps.
        const Vec3 axis = rotated(b.axis, turn);
        b.axis = axis * (1.0 / norm(axis));
        const Vec3 side = rotated(b.side_axis, turn);
        const Vec3 side_perp = side - b.axis * dot(side, b.axis);
        b.side_axis = side_perp * (1.0 / norm(side_perp));
      }
    }
    b.origin = d.start_origin + d.path.displacement(t);
    b.velocity = d.path.velocity(t);
    b.angular_velocity = d.path.angular_velocity(t);
  }
}

// A free body's velocity Verlet, both half kicks within the step (a body is one record, so
// there is no pass to save by carrying its second half into the next step): the probes and a
// checkpoint see its velocity at the step's end.
template <class Law>
void Engine<Law>::kick_free_bodies(double half_dt) {
  for (Body& b : bodies_) {
    const BodyDynamics& d = b.dynamics;
    if (!d.free()) continue;
    const Vec3 acceleration = (d.grain_force_N + d.applied_force_N) * (1.0 / d.mass_kg) + settings_.gravity;
    if (d.guided) {
      b.velocity.z += half_dt * acceleration.z;
      continue;
    }
    b.velocity += acceleration * half_dt;
    if (d.inertia_kg_m2 > 0.0) b.angular_velocity += d.grain_torque_N_m * (half_dt / d.inertia_kg_m2);
  }
}

template <class Law>
void Engine<Law>::run(std::uint64_t n_steps, std::span<const ProbeSchedule> probes) {
  RunGrains grains(*this);
  for (std::uint64_t s = 0; s < n_steps; ++s) {
    advance();
    for (const auto& schedule : probes) {
      if (schedule.every > 0 && step_ % schedule.every == 0) {
        PendingGrains* read = schedule.probe->reads() == ProbeReads::grains ? &grains : nullptr;
        StateView view{read, bodies_, body_loads_, time_, step_};
        view.body_contacts = body_contacts_;
        schedule.probe->sample(view);
      }
    }
  }
  complete_kick();
}

template <class Law>
void Engine<Law>::scale_velocities(double factor) {
  complete_kick();
  for (GrainMotion& m : particles_.motion) {
    for (double* v : {&m.vx, &m.vy, &m.vz, &m.wx, &m.wy, &m.wz}) *v *= factor;
  }
}

#define INTRUDE_ENGINE_MEMBERS(L) \
  template void Engine<L>::complete_kick(); \
  template void Engine<L>::kick_free_bodies(double half_dt); \
  template void Engine<L>::drive_body(std::size_t b, BodyPath path, double start_time_s, const Vec3& start_origin); \
  template void Engine<L>::move_bodies(double dt); \
  template bool Engine<L>::kick_range(double half_dt, std::size_t begin, std::size_t end, KickPass pass); \
  template double Engine<L>::drift_range(double dt, std::size_t begin, std::size_t end, double& speed2); \
  template void Engine<L>::step(); \
  template void Engine<L>::advance(); \
  template void Engine<L>::run(std::uint64_t n_steps, std::span<const ProbeSchedule> probes); \
  template void Engine<L>::scale_velocities(double factor);
INTRUDE_ENGINE_MEMBERS(HertzHistoryLaw)
INTRUDE_ENGINE_MEMBERS(HertzMindlinLaw)
#undef INTRUDE_ENGINE_MEMBERS

}  // namespace intrude
