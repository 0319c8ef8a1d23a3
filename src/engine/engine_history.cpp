// History carry-over: after a re-sort, each new list entry takes the spring of the old entry
// for the same pair or grain and body.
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

#define INTRUDE_ENGINE_MEMBERS(L) \
  template void Engine<L>::carry_histories(std::span<const std::uint32_t> order);
INTRUDE_ENGINE_MEMBERS(HertzHistoryLaw)
INTRUDE_ENGINE_MEMBERS(HertzMindlinLaw)
#undef INTRUDE_ENGINE_MEMBERS

}  // namespace intrude
