// The lists and their rebuild: the Verlet lists with the grains' re-sort, the near list the
// force loop screens, the body lists alone when only a body moved.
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

// out[i] = 1 where grain i and every partner of its entries in the CSR list are marked.
void marked_with_partners(const std::vector<std::uint8_t>& marked, const std::vector<std::uint32_t>& offsets,
                          const std::vector<std::uint32_t>& other, int threads, std::vector<std::uint8_t>& out) {
  const std::int64_t n = static_cast<std::int64_t>(marked.size());
  out.resize(marked.size());
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (std::int64_t s = 0; s < n; ++s) {
    const auto i = static_cast<std::size_t>(s);
    bool yes = marked[i] != 0;
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1] && yes; ++k) yes = marked[other[k]] != 0;
    out[i] = yes ? 1 : 0;
  }
}

}  // namespace

template <class Law>
void Engine<Law>::rebuild_lists() {
  // A rebuild between steps carries the springs over itself (carry_histories), from the old
  // near list and body lists kept until then; after edits or a restore, memory_ holds them
  // under the grains' ids.
  if (decomposition_.exchange != nullptr) redistribute();  // the grains and contacts this rank holds now, by id
  const bool carry = list_state_.built && !list_state_.histories_by_id;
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
  } else if (list_state_.histories_by_id) {
    memory_.restore(particles_, near_entries(), pair_history_, lists_, body_history_);
    memory_ = ContactMemory<History>{};  // 8 B per grain and 28 per contact, not needed until the next rebuild
    list_state_.histories_by_id = false;
  } else {
    body_history_.assign(lists_.body_index.size(), History{});
  }
  slab_loads_.assign(lists_.n_slabs, std::vector<BodyLoad>(bodies_.size()));
  slab_contacts_.resize(lists_.n_slabs);
  slab_deep_.assign(lists_.n_slabs, 0);
  index_near_list();
  classify_rest(ListBuild::all);
  list_state_.built = true;
  ++rebuilds_;
}

template <class Law>
void Engine<Law>::rebuild_near_list() {
  // With resting grains: the owners that, with all their Verlet partners, have rested since the
  // last near-list build keep their entries as they are.
  const std::uint8_t* unchanged = nullptr;
  if (settings_.rest.on() && rested_since_near_.size() == particles_.size()) {
    marked_with_partners(rested_since_near_, lists_.pair_offsets, lists_.pair_other, team_size(), unchanged_owner_);
    unchanged = unchanged_owner_.data();
  }
  build_near_list<StoredHistory, PositionRadius>(packed_position_, domain_, lists_, near_gap_m(), team_size(), &near_,
                                                 &pair_history_, spare_near_, spare_history_, near_scratch_, unchanged);
  std::swap(near_, spare_near_);
  std::swap(pair_history_, spare_history_);
  near_travel_m_ = 0.0;
  index_near_list();
  classify_rest(ListBuild::near);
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
void Engine<Law>::mark_touching() {
  // From the positions alone, as a restored engine sees them: each near-list entry's overlap,
  // then its two grains marked (the partners' marks in one serial pass, in list order).
  const Particles& p = particles_;
  const std::size_t n = p.size();
  touching_.assign(n, 0);
  entry_touches_.resize(near_.size());
  const MinimumImage image = domain_.minimum_image();
  const std::uint32_t* offsets = near_.offsets.data();
  const std::uint32_t* other = near_.other.data();
  std::uint8_t* touches = entry_touches_.data();
  std::uint8_t* touching = touching_.data();
  const std::int64_t n_signed = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) num_threads(team_size()) if (team_size() > 1)
  for (std::int64_t s = 0; s < n_signed; ++s) {
    const auto i = static_cast<std::size_t>(s);
    std::uint8_t any = 0;
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      const std::uint32_t j = other[k];
      const Vec3 d = image(Vec3{p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]});
      const double reach = p.radius[i] + p.radius[j];
      touches[k] = norm2(d) < reach * reach ? 1 : 0;
      any |= touches[k];
    }
    for (std::uint32_t k = lists_.body_offsets[i]; k < lists_.body_offsets[i + 1] && !any; ++k) {
      any = bodies_[lists_.body_index[k]].closest(p.position(i)).distance < p.radius[i] ? 1 : 0;
    }
    touching[i] = any;
  }
  for (std::size_t k = 0; k < near_.size(); ++k) touching[other[k]] |= touches[k];
}

template <class Law>
void Engine<Law>::set_rest(const RestSettings& rest) {
  if (rest.speed_m_s == settings_.rest.speed_m_s && rest.buffer_m == settings_.rest.buffer_m) return;
  settings_.rest = rest;
  if (!rest.on()) {
    for (std::vector<std::uint8_t>* bytes : {&resting_, &still_owner_, &rested_since_near_, &unchanged_owner_, &touching_, &entry_touches_}) {
      release_storage(*bytes);
    }
    rest_cubes_ = RestCubes{};
    resting_count_ = 0;
    return;
  }
  if (list_state_.built && !list_state_.histories_by_id) classify_rest(ListBuild::all);
}

template <class Law>
void Engine<Law>::classify_rest(ListBuild after) {
  if (!settings_.rest.on()) return;
  mark_touching();
  resting_count_ = classify_resting(particles_, bodies_, domain_, settings_.rest, touching_, rest_cubes_, resting_);
  // Still since the last near-list build: resting then and at every classification since.
  if (after == ListBuild::bodies_only && rested_since_near_.size() == resting_.size()) {
    for (std::size_t i = 0; i < resting_.size(); ++i) rested_since_near_[i] &= resting_[i];
  } else {
    rested_since_near_ = resting_;
  }
  // An owner is still when it and all its partners rest: then every pair it owns is between
  // two still grains, and their springs keep their values.
  marked_with_partners(resting_, near_.offsets, near_.other, team_size(), still_owner_);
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
  // The bodies are what wakes resting grains: a driven intruder moves while the grains beside
  // it still rest, and only the body lists see it.
  classify_rest(ListBuild::bodies_only);
  ++body_rebuilds_;
}

#define INTRUDE_ENGINE_MEMBERS(L) \
  template void Engine<L>::rebuild_lists(); \
  template void Engine<L>::rebuild_near_list(); \
  template void Engine<L>::index_near_list(); \
  template void Engine<L>::classify_rest(ListBuild after); \
  template void Engine<L>::set_rest(const RestSettings& rest); \
  template void Engine<L>::mark_touching(); \
  template void Engine<L>::rebuild_body_lists_only();
INTRUDE_ENGINE_MEMBERS(HertzHistoryLaw)
INTRUDE_ENGINE_MEMBERS(HertzMindlinLaw)
#undef INTRUDE_ENGINE_MEMBERS

}  // namespace intrude
