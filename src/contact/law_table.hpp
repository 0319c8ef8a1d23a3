#pragma once
// The contact law for every pair of grain materials and every (grain material, body) pair.
// A bed has one grain material, so the lookups in the force loop hit one cached entry.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace intrude {

template <class Law>
struct LawTable {
  std::size_t n_materials = 1;
  std::size_t n_bodies = 0;
  std::vector<Law> grain_grain;  // n_materials x n_materials, symmetric
  std::vector<Law> grain_body;   // n_materials x n_bodies

  const Law& between(std::uint8_t a, std::uint8_t b) const { return grain_grain[a * n_materials + b]; }
  const Law& with_body(std::uint8_t a, std::size_t body) const { return grain_body[a * n_bodies + body]; }

  // One law everywhere: one grain material, every body made of the same stuff.
  static LawTable uniform(const Law& law, std::size_t n_bodies) {
    LawTable t;
    t.n_materials = 1;
    t.n_bodies = n_bodies;
    t.grain_grain = {law};
    t.grain_body.assign(n_bodies, law);
    return t;
  }
};

}  // namespace intrude
