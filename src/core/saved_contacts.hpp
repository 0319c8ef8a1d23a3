#pragma once
// Active contacts by grain ids, as a checkpoint stores them: pairs oriented from the lower id.
#include <cstdint>
#include <vector>

#include "core/particles.hpp"

namespace intrude {

template <class History>
struct SavedContacts {
  std::vector<GrainId> pair_low, pair_high;
  std::vector<History> pair_history;
  std::vector<GrainId> body_grain;
  std::vector<std::uint16_t> body_index;
  std::vector<History> body_history;
};

}  // namespace intrude
