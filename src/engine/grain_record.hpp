#pragma once
// A grain, or a contact, as ranks send it (the decomposed engine, engine/engine_decomposition.cpp):
// everything a rank needs to hold the grain or its contact's spring, in one trivially copyable
// record.
#include <cstdint>

#include "core/particles.hpp"

namespace intrude {

struct GrainRecord {
  GrainMotion motion;
  GrainLoad load;
  double x, y, z, radius, mass, inv_mass, inv_inertia;
  std::uint64_t key;  // the grain's place in the one-rank order at the last build
  GrainId id;
  std::uint32_t cell;  // its cell now
  std::uint8_t material;
};

template <class History>
struct PairRecord {
  GrainId low, high;
  History history;  // oriented from the lower id
};

template <class History>
struct BodyRecord {
  GrainId grain;
  std::uint16_t body;
  History history;
};

}  // namespace intrude
