// The thread schedule: the team, each thread's slabs and grains, and the share of each colour's
// slabs per thread for the force loop.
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

#define INTRUDE_ENGINE_MEMBERS(L) \
  template bool Engine<L>::use_threads() const; \
  template int Engine<L>::team_size() const; \
  template std::pair<int, int> Engine<L>::thread_slabs(int thread, int team) const; \
  template std::pair<std::size_t, std::size_t> Engine<L>::thread_grains(int thread, int team) const; \
  template void Engine<L>::share_slabs(int team);
INTRUDE_ENGINE_MEMBERS(HertzHistoryLaw)
INTRUDE_ENGINE_MEMBERS(HertzMindlinLaw)
#undef INTRUDE_ENGINE_MEMBERS

}  // namespace intrude
