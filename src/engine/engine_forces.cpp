// The force loop and its kernels: screening a slab's entries into batches, the contact law over a
// batch, the forces' reset and the body loads' reduction.
#include "engine/engine.hpp"

#include <omp.h>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include <fmt/format.h>

#include <cmath>
#include <type_traits>

#include "contact/effective_pair.hpp"
#include "contact/hertz_history.hpp"
#include "contact/hertz_mindlin.hpp"
#include "contact/pair_batch.hpp"
#include "core/error.hpp"
#include "core/release_storage.hpp"
#include "engine/batch_motion.hpp"
#include "engine/body_lists.hpp"
#include "engine/screen_pairs.hpp"
#include "engine/sum_loads.hpp"
#include "engine/timestep.hpp"

namespace intrude {

template <class Law>
ContactKinematics Engine<Law>::pair_kinematics(std::uint32_t i, std::uint32_t j, const Vec3& d, double r) const {
  const Particles& p = particles_;
  const double ri = p.radius[i], rj = p.radius[j];
  const double radius_sum = ri + rj;
  return {d * (1.0 / r),
          radius_sum - r,
          p.velocity(i) - p.velocity(j),
          p.angular_velocity(i) * ri + p.angular_velocity(j) * rj,
          effective_radius(ri, rj),
          effective_mass(p.mass[i], p.mass[j])};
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
void Engine<Law>::evaluate_batch(ContactBatch<History>& batch, std::uint32_t n_contacts) {
  const Particles& p = particles_;
  const GrainMotion* __restrict motion = p.motion.data();
  const double* __restrict radius = p.radius.data();
  const double* __restrict mass = p.mass.data();
  const std::uint32_t* __restrict owner = batch.owner.data();
  const std::uint32_t* __restrict partner = batch.partner.data();
  const double* __restrict dx = batch.dx.data();
  const double* __restrict dy = batch.dy.data();
  const double* __restrict dz = batch.dz.data();
  double* __restrict fx = batch.fx.data();
  double* __restrict fy = batch.fy.data();
  double* __restrict fz = batch.fz.data();
  double* __restrict tx = batch.nx_ft_x.data();
  double* __restrict ty = batch.nx_ft_y.data();
  double* __restrict tz = batch.nx_ft_z.data();
  History* __restrict history = batch.history.data();
  const std::uint8_t* __restrict material = p.material.data();
  const double dt = settings_.timestep_s;
  if constexpr (kVectorisable) {
    if (laws_.n_materials == 1) {
      batch_motion(motion, owner, partner, n_contacts,
                   {batch.dvx.data(), batch.dvy.data(), batch.dvz.data(), batch.sx.data(), batch.sy.data(), batch.sz.data(),
                    batch.radius_i.data(), batch.radius_j.data(), batch.radius_sum.data(), batch.effective_radius.data(), batch.effective_mass.data()});
      evaluate_pair_batch(laws_.grain_grain.front(), n_contacts, dt, batch.dvx.data(), batch.dvy.data(),
                                batch.dvz.data(), batch.sx.data(), batch.sy.data(), batch.sz.data(), batch.radius_sum.data(),
                                batch.effective_radius.data(), batch.effective_mass.data(), dx, dy, dz, history, fx, fy,
                                fz, tx, ty, tz);
      return;
    }
  }
  for (std::uint32_t c = 0; c < n_contacts; ++c) {
    const std::uint32_t i = owner[c], j = partner[c];
    const double ri = radius[i], rj = radius[j], mi = mass[i], mj = mass[j];
    const GrainMotion &a = motion[i], &b = motion[j];
    const double r = std::sqrt(dx[c] * dx[c] + dy[c] * dy[c] + dz[c] * dz[c]);
    const double inv_r = 1.0 / r;
    const double radius_sum = ri + rj;
    const Vec3 n{dx[c] * inv_r, dy[c] * inv_r, dz[c] * inv_r};
    const ContactKinematics kinematics{n,
                                       std::max(radius_sum - r, 0.0),
                                       {a.vx - b.vx, a.vy - b.vy, a.vz - b.vz},
                                       {a.wx * ri + b.wx * rj, a.wy * ri + b.wy * rj, a.wz * ri + b.wz * rj},
                                       effective_radius(ri, rj),
                                       effective_mass(mi, mj)};
    const ContactForce f = laws_.between(material[i], material[j]).evaluate(kinematics, dt, history[c]);
    batch.radius_i[c] = ri; batch.radius_j[c] = rj;
    const Vec3 n_cross_ft = cross(n, f.tangential);
    fx[c] = f.on_i.x; fy[c] = f.on_i.y; fz[c] = f.on_i.z;
    tx[c] = n_cross_ft.x; ty[c] = n_cross_ft.y; tz[c] = n_cross_ft.z;
  }
}

template <class Law>
void Engine<Law>::force_slab(int slab, std::vector<BodyLoad>& slab_loads, std::uint8_t& deep, ContactBatch<History>& batch) {
  // Overlap guard: a pair is too deep when r < (1 - f) (r_i + r_j), a grain on a body when
  // its distance < (1 - 2 f) r_i; with the guard off neither can hold.
  const double f_deep = settings_.max_overlap_fraction;
  const double deep_pair = f_deep > 0.0 ? (1.0 - f_deep) * (1.0 - f_deep) : 0.0;
  const double deep_body = f_deep > 0.0 ? 1.0 - 2.0 * f_deep : -INFINITY;
  unsigned too_deep = 0;

  for (auto& load : slab_loads) load = BodyLoad{};
  BodyOutputs outputs{slab_loads};
  if (recorded_body_ >= 0) {
    outputs.recorded = &slab_contacts_[static_cast<std::size_t>(slab)];
    outputs.recorded->clear();
  }
  if (decomposition_.split) {
    outputs.decomposed = &decomposition_.body_records[static_cast<std::size_t>(slab)];
    outputs.decomposed->clear();
  }
  const std::uint32_t slab_end = lists_.slab_begin[slab + 1];
  const std::uint8_t* still = still_owner_.empty() ? nullptr : still_owner_.data();
  for (std::uint32_t chunk = lists_.slab_begin[slab]; chunk < slab_end; chunk += ContactBatch<History>::kChunkGrains) {
    const std::uint32_t chunk_end = std::min(slab_end, chunk + ContactBatch<History>::kChunkGrains);
    if (still == nullptr) {
      too_deep |= force_owners(chunk, chunk, chunk_end, deep_pair, deep_body, outputs, batch) ? 1u : 0u;
      continue;
    }
    // With resting grains (engine/rest_zones.hpp): the runs of owners that are not still.
    for (std::uint32_t a = chunk; a < chunk_end;) {
      while (a < chunk_end && still[a]) ++a;
      std::uint32_t b = a;
      while (b < chunk_end && !still[b]) ++b;
      if (a < b) too_deep |= force_owners(chunk, a, b, deep_pair, deep_body, outputs, batch) ? 1u : 0u;
      a = b;
    }
  }
  deep = too_deep != 0 ? 1 : 0;
}

template <class Law>
bool Engine<Law>::force_owners(std::uint32_t chunk, std::uint32_t first, std::uint32_t last, double deep_pair, double deep_body,
                               BodyOutputs& outputs, ContactBatch<History>& batch) {
  const PositionRadius* __restrict packed = packed_position_.data();
  const std::uint32_t* __restrict offsets = near_.offsets.data();
  const std::uint32_t* __restrict other = near_.other.data();
  StoredHistory* __restrict history = pair_history_.data();
  const std::uint8_t* __restrict owner_in_chunk = owner_in_chunk_.data();
  const std::uint32_t* __restrict entry = batch.entry.data();
  History* __restrict bhistory = batch.history.data();
  const MinimumImage image = domain_.minimum_image();
  // Pass 1: which of the owners' list entries touch (screen_pairs.hpp), then their histories
  // into the batch. The entries' histories are then all cleared: pass 3 writes back those of
  // the touching pairs, and a pair that has come apart forgets its history.
  const std::uint32_t k_begin = offsets[first], k_end = offsets[last];
  const ScreenResult screened = screen_pairs({packed, other, owner_in_chunk, chunk, k_begin, k_end, image, deep_pair, reinterpret_cast<const char*>(history), sizeof(StoredHistory)},
                                             {batch.owner.data(), batch.partner.data(), batch.entry.data(), batch.dx.data(),
                                              batch.dy.data(), batch.dz.data()});
  const std::uint32_t m = screened.touching;
  for (std::uint32_t c = 0; c < m; ++c) bhistory[c] = widen_history<History>(history[entry[c]]);
  std::fill(history + k_begin, history + k_end, StoredHistory{});

  // Pass 2: the contact law over the batch.
  evaluate_batch(batch, m);

  // Pass 3: the sums, in list order (flat, as pass 1), then the grain-body contacts.
  sum_batch(batch, m);
  const bool body_deep = body_contacts(first, last, deep_body, outputs);
  return screened.too_deep || body_deep;
}

template <class Law>
void Engine<Law>::sum_batch(const ContactBatch<History>& batch, std::uint32_t m) {
  StoredHistory* __restrict history = pair_history_.data();
  const std::uint32_t* __restrict entry = batch.entry.data();
  const History* __restrict bhistory = batch.history.data();
  for (std::uint32_t c = 0; c < m; ++c) history[entry[c]] = narrow_history<StoredHistory>(bhistory[c]);
  sum_loads(particles_.load.data(), {batch.fx.data(), batch.fy.data(), batch.fz.data(), batch.nx_ft_x.data(), batch.nx_ft_y.data(),
                                     batch.nx_ft_z.data(), batch.owner.data(), batch.partner.data(), batch.radius_i.data(),
                                     batch.radius_j.data()},
            m);
}

template <class Law>
bool Engine<Law>::body_contacts(std::uint32_t chunk, std::uint32_t chunk_end, double deep_body, BodyOutputs& outputs) {
  Particles& p = particles_;
  const double* __restrict radius = p.radius.data();
  const std::uint32_t* __restrict body_offsets = lists_.body_offsets.data();
  const std::uint16_t* __restrict body_index = lists_.body_index.data();
  History* __restrict body_history = body_history_.data();
  const double dt = settings_.timestep_s;
  bool too_deep = false;
  for (std::uint32_t i = chunk; i < chunk_end; ++i) {
    if (body_offsets[i] == body_offsets[i + 1]) continue;
    const double ri = radius[i];
    Vec3 force_i, torque_i;
    for (std::uint32_t k = body_offsets[i]; k < body_offsets[i + 1]; ++k) {
      const std::uint16_t b = body_index[k];
      const Body& body = bodies_[b];
      const SurfacePoint s = body.closest({p.x[i], p.y[i], p.z[i]});
      if (s.distance >= ri) {
        if (body_history[k].active()) body_history[k] = History{};
        continue;
      }
      too_deep |= s.distance < deep_body * ri;
      const ContactForce f = laws_.with_body(p.material[i], b).evaluate(body_kinematics(i, body, s), dt, body_history[k]);
      force_i += f.on_i;
      torque_i -= cross(s.normal, f.tangential) * ri;
      if (outputs.decomposed != nullptr) {
        // A ghost's contact is its owner's to count; an own grain's goes to the fold over ranks.
        if (decomposition_.ghost[i]) continue;
        outputs.decomposed->push_back({decomposition_.key[i], k - body_offsets[i], 0, b, f.on_i, cross(s.point - body.origin, f.on_i)});
      }
      BodyLoad& load = outputs.loads[b];
      load.force -= f.on_i;
      load.torque -= cross(s.point - body.origin, f.on_i);
      ++load.contacts;
      if (outputs.recorded != nullptr && b == recorded_body_) outputs.recorded->push_back({s.point, s.normal, -f.on_i});
    }
    GrainLoad& load = p.load[i];
    load.fx += force_i.x; load.fy += force_i.y; load.fz += force_i.z;
    load.tx += torque_i.x; load.ty += torque_i.y; load.tz += torque_i.z;
  }
  return too_deep;
}

template <class Law>
void Engine<Law>::forces_of_thread(int thread, int team) {
  // Called by every thread of a team (or alone, with team = 1). Two colours of slabs: a slab
  // writes its own grains and the next slab's, so slabs of one parity never write the same
  // grain, and every grain receives its contributions in the same order for any team.
  ContactBatch<History>& batch = batches_[static_cast<std::size_t>(thread)];
  const std::size_t me = static_cast<std::size_t>(thread);
  for (int colour = 0; colour < 2; ++colour) {
    claims_[colour][me].reset(colour_share_[colour][me], colour_share_[colour][me + 1]);
  }
  for (int colour = 0; colour < 2; ++colour) {
#pragma omp barrier
    // Each thread takes the slabs of its share from the front; one that is done takes the
    // rest of the others' from their backs (the cores of this machine differ in speed by
    // 10 %, and a static share left one thread waiting 15 % of the time).
    const std::vector<int>& slabs = colour_slabs_[colour];
    std::vector<SlabClaims>& claims = claims_[colour];
    auto compute = [&](std::size_t k) {
      const int s = slabs[k];
      // Each sum starts from the weight, set just before the slab that adds to it first: an
      // even slab's own, and for an odd slab the even one below it, which writes into it (the
      // lines then stay in cache for the sums, where a pass of its own sent them to memory).
      if (colour == 0) {
        reset_forces(lists_.slab_begin[s], lists_.slab_begin[std::min(s + 2, lists_.n_slabs)]);
      }
      force_slab(s, slab_loads_[s], slab_deep_[static_cast<std::size_t>(s)], batch);
    };
    for (std::size_t k; claims[me].take_front(k);) compute(k);
    for (int step = 1; step < team; ++step) {
      SlabClaims& other = claims[(me + static_cast<std::size_t>(step)) % static_cast<std::size_t>(team)];
      for (std::size_t k; other.take_back(k);) compute(k);
    }
  }
#pragma omp barrier
}

template <class Law>
void Engine<Law>::reset_forces(std::size_t begin, std::size_t end) {
  Particles& p = particles_;
  const Vec3 g = settings_.gravity;
  GrainLoad* __restrict load = p.load.data();
  const double* __restrict mass = p.mass.data();
  std::size_t i = begin;
#if defined(__AVX512F__)
  // One whole-record store a grain (the compiler's own vectorisation of the loop below scattered
  // it into pieces): m (g, 0, 0, 0, 0, 0) is m g and +0 lane by lane, as below.
  const __m512d weight_per_kg = _mm512_setr_pd(g.x, g.y, g.z, 0.0, 0.0, 0.0, 0.0, 0.0);
  for (; i < end; ++i) _mm512_store_pd(&load[i].fx, _mm512_mul_pd(_mm512_set1_pd(mass[i]), weight_per_kg));
#endif
  for (; i < end; ++i) load[i] = {mass[i] * g.x, mass[i] * g.y, mass[i] * g.z, 0.0, 0.0, 0.0, 0.0, 0.0};
}

template <class Law>
void Engine<Law>::prepare_forces() {
  const bool stale = list_state_.drift.known ? list_state_.drift.grains_moved : neighbor_lists_stale(particles_, bodies_, lists_, settings_.skin_m);
  const bool bodies_stale = list_state_.drift.known && list_state_.drift.bodies_moved;
  // Without the drift's speeds the travel since the near list's build is not known.
  const bool near_stale = !list_state_.drift.known || near_travel_m_ > 0.5 * near_gap_m();
  list_state_.drift.known = false;
  if (!list_state_.built || stale) {
    rebuild_lists();
  } else {
    if (bodies_stale) rebuild_body_lists_only();
    if (near_stale) rebuild_near_list();
  }
  if (shared_team_ != team_size() || shared_rebuild_ != rebuilds_) share_slabs(team_size());
  const std::size_t n_batches = static_cast<std::size_t>(team_size());
  if (batches_.size() < n_batches) {
    batches_.resize(n_batches);
    for (ContactBatch<History>& b : batches_) b.reserve(batch_contacts_ + kScreenSlack);
  }
}

template <class Law>
void Engine<Law>::finish_forces() {
  body_contacts_.clear();
  if (recorded_body_ >= 0 && !decomposition_.split) {  // decomposed: gathered with the loads
    for (const auto& slab : slab_contacts_) body_contacts_.insert(body_contacts_.end(), slab.begin(), slab.end());
  }
  if (decomposition_.split) {
    fold_body_loads_over_ranks();
  } else {
    for (auto& load : body_loads_) load = BodyLoad{};
    for (const auto& slab : slab_loads_) {
      for (std::size_t b = 0; b < bodies_.size(); ++b) {
        body_loads_[b].force += slab[b].force;
        body_loads_[b].torque += slab[b].torque;
        body_loads_[b].contacts += slab[b].contacts;
      }
    }
  }
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    BodyDynamics& d = bodies_[b].dynamics;
    if (!d.free()) continue;
    d.grain_force_N = body_loads_[b].force;
    d.grain_torque_N_m = body_loads_[b].torque;
  }
  step_state_.forces_current = true;
  for (std::uint8_t deep : slab_deep_) {
    if (deep) report_deep_overlap();
  }
}

template <class Law>
void Engine<Law>::evaluate_forces() {
  prepare_forces();
  const int team = team_size();
#pragma omp parallel num_threads(team) if (team > 1)
  forces_of_thread(omp_get_thread_num(), team);
  finish_forces();
}

template <class Law>
void Engine<Law>::compute_forces() {
  complete_kick();
  evaluate_forces();
}

#define INTRUDE_ENGINE_MEMBERS(L) \
  template ContactKinematics Engine<L>::pair_kinematics(std::uint32_t i, std::uint32_t j, const Vec3& d, double r) const; \
  template ContactKinematics Engine<L>::body_kinematics(std::uint32_t i, const Body& b, const SurfacePoint& s) const; \
  template void Engine<L>::evaluate_batch(ContactBatch<History>& batch, std::uint32_t n_contacts); \
  template void Engine<L>::force_slab(int slab, std::vector<BodyLoad>& slab_loads, std::uint8_t& deep, ContactBatch<History>& batch); \
  template void Engine<L>::sum_batch(const ContactBatch<History>& batch, std::uint32_t m); \
  template bool Engine<L>::force_owners(std::uint32_t chunk, std::uint32_t first, std::uint32_t last, double deep_pair, double deep_body, \
                                        BodyOutputs& outputs, ContactBatch<History>& batch); \
  template bool Engine<L>::body_contacts(std::uint32_t chunk, std::uint32_t chunk_end, double deep_body, BodyOutputs& outputs); \
  template void Engine<L>::forces_of_thread(int thread, int team); \
  template void Engine<L>::reset_forces(std::size_t begin, std::size_t end); \
  template void Engine<L>::prepare_forces(); \
  template void Engine<L>::finish_forces(); \
  template void Engine<L>::evaluate_forces(); \
  template void Engine<L>::compute_forces();
INTRUDE_ENGINE_MEMBERS(HertzHistoryLaw)
INTRUDE_ENGINE_MEMBERS(HertzMindlinLaw)
#undef INTRUDE_ENGINE_MEMBERS

}  // namespace intrude
