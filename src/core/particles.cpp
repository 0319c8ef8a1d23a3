#include "core/particles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/release_storage.hpp"

namespace intrude {

GrainId Particles::add(const GrainInit& g) {
  const double m = 4.0 / 3.0 * M_PI * g.radius * g.radius * g.radius * g.density;
  x.push_back(g.position.x); y.push_back(g.position.y); z.push_back(g.position.z);
  load.push_back(GrainLoad{});
  radius.push_back(g.radius);
  mass.push_back(m);
  motion.push_back({g.velocity.x, g.velocity.y, g.velocity.z, g.angular_velocity.x, g.angular_velocity.y, g.angular_velocity.z,
                    g.radius, m});
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.4 * m * g.radius * g.radius));
  material.push_back(g.material);
  id.push_back(next_id_);
  return next_id_++;
}

namespace {
template <class T>
void apply_order(std::vector<T>& a, std::span<const std::uint32_t> order, std::vector<T>& scratch, [[maybe_unused]] int threads) {
  scratch.resize(a.size());
  const std::int64_t n = static_cast<std::int64_t>(order.size());
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (std::int64_t k = 0; k < n; ++k) scratch[static_cast<std::size_t>(k)] = a[order[static_cast<std::size_t>(k)]];
  a.swap(scratch);
}
}  // namespace

void Particles::permute(std::span<const std::uint32_t> order, int threads) {
  std::vector<double> scratch;
  for (auto* a : {&x, &y, &z, &radius, &mass, &inv_mass, &inv_inertia}) {
    apply_order(*a, order, scratch, threads);
  }
  release_storage(scratch);
  // One record array's copy at a time (23.7 MB each at the roth2021 bed's 370,351 grains).
  {
    std::vector<GrainMotion> motion_scratch;
    apply_order(motion, order, motion_scratch, threads);
  }
  {
    std::vector<GrainLoad> load_scratch;
    apply_order(load, order, load_scratch, threads);
  }
  std::vector<GrainId> id_scratch;
  apply_order(id, order, id_scratch, threads);
  std::vector<std::uint8_t> material_scratch;
  apply_order(material, order, material_scratch, threads);
}

std::size_t Particles::index_of(GrainId grain_id) const {
  return static_cast<std::size_t>(std::find(id.begin(), id.end(), grain_id) - id.begin());
}

}  // namespace intrude
