#include "engine/engine.hpp"

#include <omp.h>

#include <fmt/format.h>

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

namespace intrude {

namespace {

// How far ahead the sums ask for a partner's force lines (in-process A/B on the 104k bed:
// 0.955 of the time at 8, 0.923 at 16, 0.927 at 32).
constexpr std::uint32_t kSumsAhead = 16;

// The contact law over a batch, one loop the compiler vectorises. A free function with
// restrict parameters and the law by value: GCC vectorises it only when it can see that nothing
// aliases (restrict on local pointers and a law held by reference are not enough).
template <class Law>
void evaluate_pairs_vectorised(const Law law, std::uint32_t n_contacts, double dt, const double* __restrict dvx,
                               const double* __restrict dvy, const double* __restrict dvz, const double* __restrict sx,
                               const double* __restrict sy, const double* __restrict sz,
                               const double* __restrict radius_sum, const double* __restrict effective_radius,
                               const double* __restrict effective_mass,
                               const double* __restrict dx, const double* __restrict dy, const double* __restrict dz,
                               typename Law::History* __restrict history,
                               double* __restrict fx, double* __restrict fy, double* __restrict fz,
                               double* __restrict tx, double* __restrict ty, double* __restrict tz) {
#pragma omp simd
  for (std::uint32_t c = 0; c < n_contacts; ++c) {
    // r from the separation again rather than a stored r^2: one store fewer per screened entry.
    // The screening may have rounded r^2 otherwise, so the overlap is clamped at 0 (a pair just
    // touching by an ulp would otherwise take the square root of a negative overlap).
    const double r = std::sqrt(dx[c] * dx[c] + dy[c] * dy[c] + dz[c] * dz[c]);
    const double inv_r = 1.0 / r;
    const double nx = dx[c] * inv_r, ny = dy[c] * inv_r, nz = dz[c] * inv_r;
    double ft_x, ft_y, ft_z, normal;
    law.evaluate_components(nx, ny, nz, std::max(radius_sum[c] - r, 0.0), dvx[c], dvy[c], dvz[c], sx[c], sy[c], sz[c],
                            effective_radius[c], effective_mass[c], dt, history[c].spring.x, history[c].spring.y,
                            history[c].spring.z, fx[c], fy[c], fz[c], ft_x, ft_y, ft_z, normal);
    tx[c] = ny * ft_z - nz * ft_y; ty[c] = nz * ft_x - nx * ft_z; tz[c] = nx * ft_y - ny * ft_x;
  }
}

}  // namespace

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
  // A rebuild between steps carries the springs over itself (carry_histories), from the old
  // near list and body lists kept until then; after edits or a restore, memory_ holds them
  // under the grains' ids.
  const bool carry = lists_valid_ && !memory_pending_;
  release_storage(owner_in_chunk_);
  if (carry) {
    std::swap(spare_near_, near_);
    std::swap(spare_history_, pair_history_);
    std::swap(old_body_offsets_, lists_.body_offsets);
    std::swap(old_body_index_, lists_.body_index);
    std::swap(old_body_history_, body_history_);
  } else {
    release_storage(spare_near_.offsets);
    release_storage(spare_near_.other);
    release_storage(spare_history_);
  }
  // near_ keeps its storage for the build below: into freshly allocated storage that build
  // took 6 times as long as into storage already used.

  // A grain added after construction may be larger than any before.
  for (double r : particles_.radius) max_radius_ = std::max(max_radius_, r);
  const std::vector<std::uint32_t> order =
      rebuild_neighbor_lists(particles_, domain_, {settings_.skin_m, max_radius_, team_size()}, lists_);
  rebuild_body_lists(particles_, bodies_, settings_.skin_m, lists_);
  const Particles& p = particles_;
  packed_position_.resize(p.size());
  const std::int64_t n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) num_threads(team_size()) if (team_size() > 1)
  for (std::int64_t s = 0; s < n; ++s) {
    const auto i = static_cast<std::size_t>(s);
    packed_position_[i] = {p.x[i], p.y[i], p.z[i], p.radius[i]};
  }
  build_near_list<StoredHistory, PositionRadius>(packed_position_, domain_, lists_, near_gap_m(), team_size(), nullptr,
                                                 nullptr, near_, pair_history_, near_scratch_);
  near_travel_m_ = 0.0;
  if (carry) {
    body_history_.assign(lists_.body_index.size(), History{});
    carry_histories(order);
  } else if (memory_pending_) {
    memory_.restore(particles_, near_entries(), pair_history_, lists_, body_history_);
    memory_ = ContactMemory<History>{};  // 8 B per grain and 28 per contact, not needed until the next rebuild
    memory_pending_ = false;
  } else {
    body_history_.assign(lists_.body_index.size(), History{});
  }
  slab_loads_.assign(lists_.n_slabs, std::vector<BodyLoad>(bodies_.size()));
  slab_deep_.assign(lists_.n_slabs, 0);
  index_near_list();
  lists_valid_ = true;
  motion_fresh_ = false;
  if (reads_motion()) motion_.resize(p.size());
  ++rebuilds_;
}

template <class Law>
void Engine<Law>::carry_histories(std::span<const std::uint32_t> order) {
  // New grain k was old grain order[k]. A pair's spring comes from the old entry of either of
  // its grains, reversed if the other grain owned it, and an inactive one is dropped: what
  // ContactMemory's round trip through the ids gives, to the bit (reversing only negates), without
  // its buckets. The old lists are those swapped aside by rebuild_lists; they stay as the near
  // list's spare arrays for its next build.
  const std::uint32_t* __restrict old_offsets = spare_near_.offsets.data();
  const std::uint32_t* __restrict old_other = spare_near_.other.data();
  const StoredHistory* __restrict old_history = spare_history_.data();
  const std::int64_t n = static_cast<std::int64_t>(particles_.size());
#pragma omp parallel for schedule(static) num_threads(team_size()) if (team_size() > 1)
  for (std::int64_t s = 0; s < n; ++s) {
    const auto i = static_cast<std::size_t>(s);
    const std::uint32_t was = order[i];
    // The old entry of `owner` for `partner`, if there was one, into `spring` (reversed when the
    // pair's owner has changed).
    auto carry_from = [&](std::uint32_t owner, std::uint32_t partner, bool reverse, StoredHistory& spring) {
      for (std::uint32_t m = old_offsets[owner]; m < old_offsets[owner + 1]; ++m) {
        if (old_other[m] != partner) continue;
        const History h = widen_history<History>(old_history[m]);
        if (h.active()) spring = narrow_history<StoredHistory>(reverse ? h.reversed() : h);
        return true;
      }
      return false;
    };
    for (std::uint32_t k = near_.offsets[i]; k < near_.offsets[i + 1]; ++k) {
      const std::uint32_t partner_was = order[near_.other[k]];
      if (!carry_from(was, partner_was, false, pair_history_[k])) carry_from(partner_was, was, true, pair_history_[k]);
    }
    for (std::uint32_t k = lists_.body_offsets[i]; k < lists_.body_offsets[i + 1]; ++k) {
      for (std::uint32_t m = old_body_offsets_[was]; m < old_body_offsets_[was + 1]; ++m) {
        if (old_body_index_[m] == lists_.body_index[k] && old_body_history_[m].active()) body_history_[k] = old_body_history_[m];
      }
    }
  }
}

template <class Law>
void Engine<Law>::rebuild_near_list() {
  build_near_list<StoredHistory, PositionRadius>(packed_position_, domain_, lists_, near_gap_m(), team_size(), &near_,
                                                 &pair_history_, spare_near_, spare_history_, near_scratch_);
  std::swap(near_, spare_near_);
  std::swap(pair_history_, spare_history_);
  near_travel_m_ = 0.0;
  index_near_list();
  ++near_rebuilds_;
}

template <class Law>
void Engine<Law>::index_near_list() {
  // Chunks start at each slab's first grain, every ContactBatch::kChunkGrains grains.
  constexpr std::uint32_t kChunk = ContactBatch<History>::kChunkGrains;
  const std::uint32_t* offsets = near_.offsets.data();
  owner_in_chunk_.resize(near_.size());
  std::uint8_t* owner_in_chunk = owner_in_chunk_.data();
  std::size_t most = 0;
  const int n_slabs = lists_.n_slabs;
#pragma omp parallel for schedule(static) reduction(max : most) num_threads(team_size()) if (team_size() > 1)
  for (int s = 0; s < n_slabs; ++s) {
    const std::uint32_t slab_end = lists_.slab_begin[s + 1];
    for (std::uint32_t c = lists_.slab_begin[s]; c < slab_end; c += kChunk) {
      const std::uint32_t chunk_end = std::min(slab_end, c + kChunk);
      most = std::max<std::size_t>(most, offsets[chunk_end] - offsets[c]);
      for (std::uint32_t i = c; i < chunk_end; ++i) {
        std::fill(owner_in_chunk + offsets[i], owner_in_chunk + offsets[i + 1], static_cast<std::uint8_t>(i - c));
      }
    }
  }
  // The batches only grow, so a near-list build rarely allocates.
  if (most > batch_contacts_) {
    batch_contacts_ = most;
    for (ContactBatch<History>& b : batches_) b.reserve(batch_contacts_ + kScreenSlack);
  }
}

template <class Law>
void Engine<Law>::add_free_grains(std::span<const GrainInit> grains) {
  complete_kick();
  if (lists_valid_) {
    memory_.remember(particles_, near_entries(), pair_history_, lists_, body_history_);
    memory_pending_ = true;
  }
  lists_valid_ = false;
  drift_known_ = false;
  motion_fresh_ = false;
  const Vec3 g = settings_.gravity;
  for (const GrainInit& grain : grains) {
    particles_.add(grain);
    const std::size_t i = particles_.size() - 1;
    particles_.fx[i] = particles_.mass[i] * g.x;
    particles_.fy[i] = particles_.mass[i] * g.y;
    particles_.fz[i] = particles_.mass[i] * g.z;
  }
}

template <class Law>
void Engine<Law>::scale_velocities(double factor) {
  complete_kick();
  motion_fresh_ = false;
  Particles& p = particles_;
  for (auto* a : {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) {
    for (double& v : *a) v *= factor;
  }
}

template <class Law>
Particles Engine<Law>::release_particles() {
  Particles out = std::move(particles_);
  particles_ = Particles{};
  lists_ = NeighborLists{};
  near_ = NearList{};
  spare_near_ = NearList{};
  release_storage(pair_history_);
  release_storage(spare_history_);
  release_storage(near_scratch_);
  release_storage(body_history_);
  memory_ = ContactMemory<History>{};
  release_storage(packed_position_);
  release_storage(motion_);
  release_storage(owner_in_chunk_);
  release_storage(batches_);
  release_storage(old_body_offsets_);
  release_storage(old_body_index_);
  release_storage(old_body_history_);
  lists_valid_ = false;
  forces_valid_ = false;
  memory_pending_ = false;
  return out;
}

template <class Law>
void Engine<Law>::rebuild_body_lists_only() {
  // The grains keep their order, so a grain's old and new entries sit side by side: each new
  // entry takes the history of the old entry for the same body, if there was one.
  std::swap(old_body_offsets_, lists_.body_offsets);
  std::swap(old_body_index_, lists_.body_index);
  std::swap(old_body_history_, body_history_);
  rebuild_body_lists(particles_, bodies_, settings_.skin_m, lists_);
  body_history_.assign(lists_.body_index.size(), History{});
  const std::size_t n = particles_.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = lists_.body_offsets[i]; k < lists_.body_offsets[i + 1]; ++k) {
      for (std::uint32_t o = old_body_offsets_[i]; o < old_body_offsets_[i + 1]; ++o) {
        if (old_body_index_[o] == lists_.body_index[k]) body_history_[k] = old_body_history_[o];
      }
    }
  }
  ++body_rebuilds_;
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
void Engine<Law>::evaluate_batch(ContactBatch<History>& batch, std::uint32_t n_contacts) {
  const Particles& p = particles_;
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict wx = p.wx.data();
  const double* __restrict wy = p.wy.data();
  const double* __restrict wz = p.wz.data();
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
      batch_motion(motion_.data(), owner, partner, n_contacts,
                   {batch.dvx.data(), batch.dvy.data(), batch.dvz.data(), batch.sx.data(), batch.sy.data(), batch.sz.data(),
                    batch.radius_i.data(), batch.radius_j.data(), batch.radius_sum.data(), batch.effective_radius.data(), batch.effective_mass.data()});
      evaluate_pairs_vectorised(laws_.grain_grain.front(), n_contacts, dt, batch.dvx.data(), batch.dvy.data(),
                                batch.dvz.data(), batch.sx.data(), batch.sy.data(), batch.sz.data(), batch.radius_sum.data(),
                                batch.effective_radius.data(), batch.effective_mass.data(), dx, dy, dz, history, fx, fy,
                                fz, tx, ty, tz);
      return;
    }
  }
  for (std::uint32_t c = 0; c < n_contacts; ++c) {
    const std::uint32_t i = owner[c], j = partner[c];
    const double ri = radius[i], rj = radius[j], mi = mass[i], mj = mass[j];
    const double r = std::sqrt(dx[c] * dx[c] + dy[c] * dy[c] + dz[c] * dz[c]);
    const double inv_r = 1.0 / r;
    const double radius_sum = ri + rj;
    const Vec3 n{dx[c] * inv_r, dy[c] * inv_r, dz[c] * inv_r};
    const ContactKinematics kinematics{n,
                                       std::max(radius_sum - r, 0.0),
                                       {vx[i] - vx[j], vy[i] - vy[j], vz[i] - vz[j]},
                                       {wx[i] * ri + wx[j] * rj, wy[i] * ri + wy[j] * rj, wz[i] * ri + wz[j] * rj},
                                       ri * rj / radius_sum,
                                       mi * mj / (mi + mj)};
    const ContactForce f = laws_.between(material[i], material[j]).evaluate(kinematics, dt, history[c]);
    batch.radius_i[c] = ri; batch.radius_j[c] = rj;
    const Vec3 n_cross_ft = cross(n, f.tangential);
    fx[c] = f.on_i.x; fy[c] = f.on_i.y; fz[c] = f.on_i.z;
    tx[c] = n_cross_ft.x; ty[c] = n_cross_ft.y; tz[c] = n_cross_ft.z;
  }
}

template <class Law>
void Engine<Law>::force_slab(int slab, std::vector<BodyLoad>& slab_loads, std::uint8_t& deep, ContactBatch<History>& batch) {
  // Raw restrict pointers: the arrays never alias, and saying so keeps them in registers.
  Particles& p = particles_;
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict radius = p.radius.data();
  const std::uint8_t* __restrict material = p.material.data();
  const PositionRadius* __restrict packed = packed_position_.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict fz = p.fz.data();
  double* __restrict tx = p.tx.data();
  double* __restrict ty = p.ty.data();
  double* __restrict tz = p.tz.data();
  const std::uint32_t* __restrict offsets = near_.offsets.data();
  const std::uint32_t* __restrict other = near_.other.data();
  const std::uint32_t* __restrict body_offsets = lists_.body_offsets.data();
  const std::uint16_t* __restrict body_index = lists_.body_index.data();
  StoredHistory* __restrict history = pair_history_.data();
  History* __restrict body_history = body_history_.data();
  const std::uint8_t* __restrict owner_in_chunk = owner_in_chunk_.data();
  std::uint32_t* __restrict owner = batch.owner.data();
  std::uint32_t* __restrict partner = batch.partner.data();
  std::uint32_t* __restrict entry = batch.entry.data();
  double* __restrict bdx = batch.dx.data();
  double* __restrict bdy = batch.dy.data();
  double* __restrict bdz = batch.dz.data();
  History* __restrict bhistory = batch.history.data();
  const double* __restrict bfx = batch.fx.data();
  const double* __restrict bfy = batch.fy.data();
  const double* __restrict bfz = batch.fz.data();
  const double* __restrict btx = batch.nx_ft_x.data();
  const double* __restrict bty = batch.nx_ft_y.data();
  const double* __restrict btz = batch.nx_ft_z.data();
  const double* __restrict bradius_i = batch.radius_i.data();
  const double* __restrict bradius_j = batch.radius_j.data();
  const double dt = settings_.timestep_s;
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
  const std::uint32_t slab_end = lists_.slab_begin[slab + 1];
  for (std::uint32_t chunk = lists_.slab_begin[slab]; chunk < slab_end; chunk += ContactBatch<History>::kChunkGrains) {
    const std::uint32_t chunk_end = std::min(slab_end, chunk + ContactBatch<History>::kChunkGrains);
    // Pass 1: which of the chunk's list entries touch (screen_pairs.hpp), then their histories
    // into the batch. The chunk's histories are then all cleared: pass 3 writes back those of
    // the touching pairs, and a pair that has come apart forgets its history.
    const std::uint32_t k_begin = offsets[chunk], k_end = offsets[chunk_end];
    const ScreenResult screened = screen_pairs({packed, other, owner_in_chunk, chunk, k_begin, k_end, lx, ly, lz, inv_lx, inv_ly, inv_lz, deep_pair, reinterpret_cast<const char*>(history), sizeof(StoredHistory)},
                                               {owner, partner, entry, bdx, bdy, bdz});
    const std::uint32_t m = screened.touching;
    too_deep |= screened.too_deep ? 1u : 0u;
    for (std::uint32_t c = 0; c < m; ++c) bhistory[c] = widen_history<History>(history[entry[c]]);
    std::fill(history + k_begin, history + k_end, StoredHistory{});

    // Pass 2: the contact law over the batch.
    evaluate_batch(batch, m);

    // Pass 3: the sums, in list order (flat, as pass 1), then the grain-body contacts.
    for (std::uint32_t c = 0; c < m; ++c) {
      // The partners' forces are the pass's scattered loads (six lines each): asked for ahead.
      const std::uint32_t ahead = partner[std::min(c + kSumsAhead, m - 1)];
      __builtin_prefetch(&fx[ahead], 1); __builtin_prefetch(&fy[ahead], 1); __builtin_prefetch(&fz[ahead], 1);
      __builtin_prefetch(&tx[ahead], 1); __builtin_prefetch(&ty[ahead], 1); __builtin_prefetch(&tz[ahead], 1);
      history[entry[c]] = narrow_history<StoredHistory>(bhistory[c]);
      const std::uint32_t i = owner[c], j = partner[c];
      const double ri = bradius_i[c], rj = bradius_j[c];
      fx[i] += bfx[c]; fy[i] += bfy[c]; fz[i] += bfz[c];
      tx[i] -= ri * btx[c]; ty[i] -= ri * bty[c]; tz[i] -= ri * btz[c];
      fx[j] -= bfx[c]; fy[j] -= bfy[c]; fz[j] -= bfz[c];
      tx[j] -= rj * btx[c]; ty[j] -= rj * bty[c]; tz[j] -= rj * btz[c];
    }
    for (std::uint32_t i = chunk; i < chunk_end; ++i) {
      if (body_offsets[i] == body_offsets[i + 1]) continue;
      const double ri = radius[i];
      Vec3 force_i, torque_i;
      for (std::uint32_t k = body_offsets[i]; k < body_offsets[i + 1]; ++k) {
        const std::uint16_t b = body_index[k];
        const Body& body = bodies_[b];
        const SurfacePoint s = body.closest({x[i], y[i], z[i]});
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
  }
  deep = too_deep != 0 ? 1 : 0;
}

template <class Law>
bool Engine<Law>::use_threads() const {
  // Below a few thousand grains a parallel region costs more than it saves.
  return settings_.threads > 1 && particles_.size() > 2048;
}

template <class Law>
int Engine<Law>::team_size() const {
  return use_threads() ? settings_.threads : 1;
}

template <class Law>
std::pair<int, int> Engine<Law>::thread_slabs(int thread, int team) const {
  // Whole slabs per thread for the kicks, the drift and the zeroing of forces, so that a grain's
  // data stays in the cache of the core that works on it. The force loop shares the slabs of
  // each colour separately (share_slabs), mostly along the same lines.
  return {thread * lists_.n_slabs / team, (thread + 1) * lists_.n_slabs / team};
}

template <class Law>
std::pair<std::size_t, std::size_t> Engine<Law>::thread_grains(int thread, int team) const {
  const auto [first, last] = thread_slabs(thread, team);
  return {lists_.slab_begin[first], lists_.slab_begin[last]};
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
  // Restrict pointers, or the compiler assumes the arrays may overlap and does not vectorise.
  Particles& p = particles_;
  const Vec3 g = settings_.gravity;
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict fz = p.fz.data();
  double* __restrict tx = p.tx.data();
  double* __restrict ty = p.ty.data();
  double* __restrict tz = p.tz.data();
  const double* __restrict mass = p.mass.data();
#pragma omp simd
  for (std::size_t i = begin; i < end; ++i) {
    fx[i] = mass[i] * g.x; fy[i] = mass[i] * g.y; fz[i] = mass[i] * g.z;
    tx[i] = 0.0; ty[i] = 0.0; tz[i] = 0.0;
  }
}

template <class Law>
void Engine<Law>::share_slabs(int team) {
  // Each colour's slabs are shared out in runs of about equal work (list entries plus grains),
  // so that no thread waits at the barrier between the colours: with whole blocks of slabs
  // per thread, 10 slabs on 2 threads gave one thread 3 slabs of a colour and the other 2.
  // Who computes a slab does not change the order of the sums, so the trajectory still does
  // not depend on the team.
  for (int colour = 0; colour < 2; ++colour) {
    std::vector<int>& slabs = colour_slabs_[colour];
    slabs.clear();
    std::vector<double> work_before{0.0};
    for (int s = colour; s < lists_.n_slabs; s += 2) {
      const std::uint32_t a = lists_.slab_begin[s], b = lists_.slab_begin[s + 1];
      slabs.push_back(s);
      work_before.push_back(work_before.back() + (lists_.pair_offsets[b] - lists_.pair_offsets[a]) + (b - a));
    }
    std::vector<std::size_t>& share = colour_share_[colour];
    share.assign(static_cast<std::size_t>(team) + 1, slabs.size());
    share[0] = 0;
    std::size_t k = 0;
    for (int t = 1; t < team; ++t) {
      const double target = work_before.back() * t / team;
      while (k < slabs.size() && work_before[k + 1] <= target) ++k;
      // The boundary nearer the target: before slab k or after it.
      if (k < slabs.size() && work_before[k + 1] - target < target - work_before[k]) ++k;
      share[static_cast<std::size_t>(t)] = std::max(k, share[static_cast<std::size_t>(t) - 1]);
    }
  }
  for (auto& claims : claims_) {
    if (claims.size() != static_cast<std::size_t>(team)) claims = std::vector<SlabClaims>(static_cast<std::size_t>(team));
  }
  shared_team_ = team;
  shared_rebuild_ = rebuilds_;
}

template <class Law>
void Engine<Law>::prepare_forces() {
  const bool stale = drift_known_ ? drift_stale_ : neighbor_lists_stale(particles_, bodies_, lists_, settings_.skin_m);
  const bool bodies_stale = drift_known_ && bodies_stale_;
  // Without the drift's speeds the travel since the near list's build is not known.
  const bool near_stale = !drift_known_ || near_travel_m_ > 0.5 * near_gap_m();
  drift_known_ = false;
  if (!lists_valid_ || stale) {
    rebuild_lists();
  } else {
    if (bodies_stale) rebuild_body_lists_only();
    if (near_stale) rebuild_near_list();
  }
  if (!motion_fresh_ && reads_motion()) {
    motion_.resize(particles_.size());
    record_motion(0, particles_.size());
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

template <class Law>
void Engine<Law>::complete_kick() {
  if (!kick_pending_) return;
  kick_pending_ = false;
  motion_fresh_ = false;
  const int team = team_size();
  thread_bad_kick_.assign(static_cast<std::size_t>(team), 0);
#pragma omp parallel num_threads(team) if (team > 1)
  {
    const int t = omp_get_thread_num();
    const auto [begin, end] = thread_grains(t, team);
    const bool finite = kick_range(0.5 * settings_.timestep_s, begin, end, {.check = true});
    thread_bad_kick_[static_cast<std::size_t>(t)] = finite ? 0 : 1;
  }
  for (std::uint8_t bad : thread_bad_kick_) {
    if (bad) report_bad_grain("velocity");
  }
}

template <class Law>
bool Engine<Law>::kick_range(double half_dt, std::size_t begin, std::size_t end, KickPass pass) {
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
  auto kick_one = [=](std::size_t i) {
    const double a = half_dt * inv_mass[i];
    vx[i] += a * fx[i]; vy[i] += a * fy[i]; vz[i] += a * fz[i];
    const double b = half_dt * inv_inertia[i];
    wx[i] += b * tx[i]; wy[i] += b * ty[i]; wz[i] += b * tz[i];
  };
  // The pending half kick is applied as before, one kick after the other, so the velocities
  // are the same to the bit as with a pass of its own. A NaN or Inf anywhere makes the sum of
  // squares non-finite; checked after both kicks (a velocity that is finite after the two was
  // finite after the first, as both add the same finite a F).
  double sum = 0.0;
  auto check_one = [&](std::size_t i) {
    sum += (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]) + (wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]);
  };
  if (pass.twice) {
#pragma omp simd reduction(+ : sum)
    for (std::size_t i = begin; i < end; ++i) {
      kick_one(i);
      kick_one(i);
      if (pass.check) check_one(i);
    }
  } else {
#pragma omp simd reduction(+ : sum)
    for (std::size_t i = begin; i < end; ++i) {
      kick_one(i);
      if (pass.check) check_one(i);
    }
  }
  // The law's records from the kicked velocities, still in L1 (the caller kicks blocks of a few
  // hundred grains); in a loop of their own, as their strided stores keep a loop from vectorising.
  if (pass.record) record_motion(begin, end);
  return std::isfinite(sum);
}

template <class Law>
void Engine<Law>::record_motion(std::size_t begin, std::size_t end) {
  const Particles& p = particles_;
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict wx = p.wx.data();
  const double* __restrict wy = p.wy.data();
  const double* __restrict wz = p.wz.data();
  const double* __restrict radius = p.radius.data();
  const double* __restrict mass = p.mass.data();
  GrainMotion* __restrict motion = motion_.data();
  for (std::size_t i = begin; i < end; ++i) {
    const double r = radius[i];
    motion[i] = {vx[i], vy[i], vz[i], wx[i] * r, wy[i] * r, wz[i] * r, r, mass[i]};
  }
}

template <class Law>
double Engine<Law>::drift_range(double dt, std::size_t begin, std::size_t end, double& speed2) {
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
  double local = 0.0, finite = 0.0, fastest = 0.0;
  unsigned outside = 0;
  PositionRadius* __restrict packed = packed_position_.data();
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
    for (std::size_t i = begin; i < end; ++i) {
      x[i] += dt * vx[i]; y[i] += dt * vy[i]; z[i] += dt * vz[i];
      const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
      local = std::max(local, dx * dx + dy * dy + dz * dz);
      fastest = std::max(fastest, vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
      guard(i, finite, outside);
    }
  } else {
#pragma omp simd reduction(+ : finite) reduction(| : outside)
    for (std::size_t i = begin; i < end; ++i) {
      x[i] += dt * vx[i]; y[i] += dt * vy[i]; z[i] += dt * vz[i];
      guard(i, finite, outside);
    }
  }
  // The packed records in a loop of their own: their stores are strided, and in the loop
  // above they kept it from vectorising (3 % of the step).
  if (have_packed) {
    for (std::size_t i = begin; i < end; ++i) {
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
  if (!forces_valid_) compute_forces();
  // Two parallel regions per step: the last step's second half kick with this one's first,
  // and the drift; then (after any list rebuild, which is serial) the forces. Each thread
  // works on the same grains throughout.
  const int team = team_size();
  thread_result_.resize(static_cast<std::size_t>(team));
  thread_speed2_.resize(static_cast<std::size_t>(team));
  thread_bad_kick_.assign(static_cast<std::size_t>(team), 0);
  const bool have_origin = lists_valid_ && lists_.x0.size() == particles_.size();
  const bool record = reads_motion() && motion_.size() == particles_.size();
  const KickPass kicks{.twice = kick_pending_, .check = kick_pending_, .record = record};
#pragma omp parallel num_threads(team) if (team > 1)
  {
    const int t = omp_get_thread_num();
    const auto [begin, end] = thread_grains(t, team);
    // Kick and drift block by block, so the drift finds the kicked velocities in L1.
    constexpr std::size_t kBlock = 512;
    double largest = 0.0, speed2 = 0.0;
    bool finite = true;
    for (std::size_t b = begin; b < end; b += kBlock) {
      const std::size_t block_end = std::min(end, b + kBlock);
      finite &= kick_range(0.5 * dt, b, block_end, kicks);
      largest = std::max(largest, drift_range(dt, b, block_end, speed2));
    }
    thread_result_[static_cast<std::size_t>(t)] = largest;
    thread_speed2_[static_cast<std::size_t>(t)] = speed2;
    thread_bad_kick_[static_cast<std::size_t>(t)] = finite ? 0 : 1;
  }
  kick_pending_ = false;
  // The last step's kick failing is reported first, at that step (as if it had run alone).
  for (std::uint8_t bad : thread_bad_kick_) {
    if (bad) report_bad_grain("velocity");
  }
  double max2 = 0.0, speed2 = 0.0;
  for (double r : thread_result_) max2 = std::max(max2, r);
  for (double v2 : thread_speed2_) speed2 = std::max(speed2, v2);
  near_travel_m_ += dt * std::sqrt(speed2);
  for (Body& b : bodies_) b.origin += b.velocity * dt;
  motion_fresh_ = record;
  drift_known_ = have_origin;
  drift_stale_ = max2 > 0.25 * settings_.skin_m * settings_.skin_m;
  bodies_stale_ = have_origin && bodies_moved_past_half_skin(bodies_, lists_, settings_.skin_m);
  ++step_;
  time_ = static_cast<double>(step_) * dt;
  if (max2 == INFINITY) report_bad_grain("position");

  evaluate_forces();
  kick_pending_ = true;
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
    for (std::uint32_t k = near_.offsets[i]; k < near_.offsets[i + 1]; ++k) {
      const std::uint32_t j = near_.other[k];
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
    advance();
    for (const auto& schedule : probes) {
      if (schedule.every > 0 && step_ % schedule.every == 0) {
        schedule.probe->sample(StateView{&pending_grains, this, bodies_, body_loads_, time_, step_});
      }
    }
  }
  complete_kick();
}

template <class Law>
SavedContacts<typename Law::History> Engine<Law>::saved_contacts() const {
  SavedContacts<History> out;
  if (!lists_valid_) return out;
  const Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = near_.offsets[i]; k < near_.offsets[i + 1]; ++k) {
      const History h = widen_history<History>(pair_history_[k]);
      if (!h.active()) continue;
      const GrainId a = p.id[i], b = p.id[near_.other[k]];
      out.pair_low.push_back(std::min(a, b));
      out.pair_high.push_back(std::max(a, b));
      out.pair_history.push_back(a < b ? h : h.reversed());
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
