#pragma once
// Carries contact history across changes the lists cannot follow by index: edits to the grains
// between steps and checkpoint restores (a rebuild between steps carries it through the
// re-sort's order instead, Engine::carry_histories, to the same bits). The active entries are
// remembered under the grains' stable ids (a pair under its lower id, oriented from it); after
// the rebuild each new entry looks its history up again. History types provide active() and
// reversed() (the history seen from the other grain).
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include "core/particles.hpp"
#include "core/saved_contacts.hpp"
#include "neighbor/neighbor_lists.hpp"

namespace intrude {

// A history as the engine stores it per list entry, to and from the law's own: the same type,
// or a compact one with from() and widen() (HertzHistoryLaw::StoredHistory).
template <class History, class Stored>
History widen_history(const Stored& s) {
  if constexpr (std::is_same_v<History, Stored>) return s;
  else return s.widen();
}
template <class Stored, class History>
Stored narrow_history(const History& h) {
  if constexpr (std::is_same_v<History, Stored>) return h;
  else return Stored::from(h);
}

// A list of grain pairs in CSR form: the Verlet list's (NeighborLists) or the near list's.
struct PairEntries {
  std::span<const std::uint32_t> offsets;  // n + 1
  std::span<const std::uint32_t> other;
  static PairEntries of(const NeighborLists& lists) { return {lists.pair_offsets, lists.pair_other}; }
};

template <class History>
class ContactMemory {
 public:
  // Takes contacts saved elsewhere (a checkpoint) as if they had been remembered.
  void assign(std::size_t slots, const SavedContacts<History>& saved) {
    pairs_.reset(slots);
    bodies_.reset(slots);
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t k = 0; k < saved.pair_low.size(); ++k) {
        pairs_.put(pass, saved.pair_low[k], saved.pair_high[k], saved.pair_history[k]);
      }
      for (std::size_t k = 0; k < saved.body_grain.size(); ++k) {
        bodies_.put(pass, saved.body_grain[k], saved.body_index[k], saved.body_history[k]);
      }
      if (pass == 0) { pairs_.allocate(); bodies_.allocate(); }
    }
  }

  // pair_history is per entry of `pairs`, body_history per entry of the lists' body lists.
  template <class PairStored>
  void remember(const Particles& p, const NeighborLists& lists, const std::vector<PairStored>& pair_history,
                const std::vector<History>& body_history) {
    remember(p, PairEntries::of(lists), pair_history, lists, body_history);
  }
  template <class PairStored>
  void remember(const Particles& p, PairEntries pairs, const std::vector<PairStored>& pair_history,
                const NeighborLists& lists, const std::vector<History>& body_history) {
    const std::size_t n = p.size();
    GrainId max_id = 0;
    for (GrainId g : p.id) max_id = std::max(max_id, g);
    const std::size_t slots = n == 0 ? 0 : static_cast<std::size_t>(max_id) + 1;

    pairs_.reset(slots);
    bodies_.reset(slots);
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < n; ++i) {
        for (std::uint32_t k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k) {
          const History h = widen_history<History>(pair_history[k]);
          if (!h.active()) continue;
          const GrainId a = p.id[i], b = p.id[pairs.other[k]];
          if (a < b) pairs_.put(pass, a, b, h);
          else pairs_.put(pass, b, a, h.reversed());
        }
        for (std::uint32_t k = lists.body_offsets[i]; k < lists.body_offsets[i + 1]; ++k) {
          if (body_history[k].active()) bodies_.put(pass, p.id[i], lists.body_index[k], body_history[k]);
        }
      }
      if (pass == 0) { pairs_.allocate(); bodies_.allocate(); }
    }
  }

  // Fills histories for freshly built lists; entries not remembered start empty.
  template <class PairStored>
  void restore(const Particles& p, const NeighborLists& lists, std::vector<PairStored>& pair_history,
               std::vector<History>& body_history) const {
    restore(p, PairEntries::of(lists), pair_history, lists, body_history);
  }
  template <class PairStored>
  void restore(const Particles& p, PairEntries pairs, std::vector<PairStored>& pair_history, const NeighborLists& lists,
               std::vector<History>& body_history) const {
    pair_history.assign(pairs.other.size(), PairStored{});
    body_history.assign(lists.body_index.size(), History{});
    if (pairs_.empty() && bodies_.empty()) return;
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::uint32_t k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k) {
        const GrainId a = p.id[i], b = p.id[pairs.other[k]];
        if (a < b) {
          if (const History* h = pairs_.find(a, b)) pair_history[k] = narrow_history<PairStored>(*h);
        } else if (const History* h = pairs_.find(b, a)) {
          pair_history[k] = narrow_history<PairStored>(h->reversed());
        }
      }
      for (std::uint32_t k = lists.body_offsets[i]; k < lists.body_offsets[i + 1]; ++k) {
        if (const History* h = bodies_.find(p.id[i], lists.body_index[k])) body_history[k] = *h;
      }
    }
  }

 private:
  // Entries bucketed by their first key, filled in two passes (count, then place).
  struct Buckets {
    std::vector<std::uint32_t> start, fill;
    std::vector<std::uint32_t> second;
    std::vector<History> value;

    void reset(std::size_t slots) {
      start.assign(slots + 1, 0);
      second.clear();
      value.clear();
    }
    void put(int pass, std::uint32_t first, std::uint32_t other, const History& h) {
      if (pass == 0) { ++start[first + 1]; return; }
      const std::uint32_t at = fill[first]++;
      second[at] = other;
      value[at] = h;
    }
    void allocate() {
      for (std::size_t s = 1; s < start.size(); ++s) start[s] += start[s - 1];
      fill.assign(start.begin(), start.end() - (start.empty() ? 0 : 1));
      second.resize(start.empty() ? 0 : start.back());
      value.resize(second.size());
    }
    const History* find(std::uint32_t first, std::uint32_t other) const {
      if (first + 1 >= start.size()) return nullptr;
      for (std::uint32_t k = start[first]; k < start[first + 1]; ++k) {
        if (second[k] == other) return &value[k];
      }
      return nullptr;
    }
    bool empty() const { return value.empty(); }
  };

  Buckets pairs_, bodies_;
};

}  // namespace intrude
