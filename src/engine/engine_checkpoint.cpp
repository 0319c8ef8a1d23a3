// Checkpoint save and restore: the active contacts by grain ids, and exact continuation.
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
SavedContacts<typename Law::History> Engine<Law>::saved_contacts() const {
  SavedContacts<History> out;
  if (!list_state_.built) return out;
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
  list_state_.histories_by_id = true;
  list_state_.built = false;
  list_state_.drift.known = false;
  step_ = step;
  time_ = static_cast<double>(step_) * settings_.timestep_s;
  // The saved forces are those of the saved state (see engine.hpp): kept, not re-evaluated.
  rebuild_lists();
  step_state_.forces_current = true;
}

#define INTRUDE_ENGINE_MEMBERS(L) \
  template SavedContacts<typename L::History> Engine<L>::saved_contacts() const; \
  template void Engine<L>::restore(const SavedContacts<History>& contacts, std::uint64_t step);
INTRUDE_ENGINE_MEMBERS(HertzHistoryLaw)
INTRUDE_ENGINE_MEMBERS(HertzMindlinLaw)
#undef INTRUDE_ENGINE_MEMBERS

}  // namespace intrude
