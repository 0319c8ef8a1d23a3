#include "engine/body_lists.hpp"

namespace intrude {

void rebuild_body_lists(const Particles& p, std::span<const Body> bodies, double skin, NeighborLists& lists) {
  const std::size_t n = p.size();
  const double reach = kBodyReach * skin;
  lists.body_offsets.assign(n + 1, 0);
  lists.body_index.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 xi = p.position(i);
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      if (bodies[b].closest(xi).distance < p.radius[i] + reach) lists.body_index.push_back(static_cast<std::uint16_t>(b));
    }
    lists.body_offsets[i + 1] = static_cast<std::uint32_t>(lists.body_index.size());
  }
  lists.body_origin0.resize(bodies.size());
  lists.body_axis0.resize(bodies.size());
  lists.body_side_axis0.resize(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    lists.body_origin0[b] = bodies[b].origin;
    lists.body_axis0[b] = bodies[b].axis;
    lists.body_side_axis0[b] = bodies[b].side_axis;
  }
}

bool bodies_moved_past_half_skin(std::span<const Body> bodies, const NeighborLists& lists, double skin) {
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const Body& body = bodies[b];
    const Vec3 shift = body.origin - lists.body_origin0[b];
    const Vec3& axis0 = lists.body_axis0[b];
    const Vec3& side0 = lists.body_side_axis0[b];
    if (body.axis == axis0 && body.side_axis == side0) {
      if (norm2(shift) > 0.25 * skin * skin) return true;
      continue;
    }
    // Turned: a surface point at r from the origin has moved by at most |shift| + |R - I| r,
    // and the spectral norm of R - I is at most its Frobenius norm, read off the three axes.
    const double turn = std::sqrt(norm2(body.axis - axis0) + norm2(body.side_axis - side0) +
                                  norm2(body.own_y() - cross(axis0, side0)));
    if (norm(shift) + turn * body.reach_from_origin_m() > 0.5 * skin) return true;
  }
  return false;
}

bool neighbor_lists_stale(const Particles& p, std::span<const Body> bodies, const NeighborLists& lists, double skin) {
  if (lists.body_origin0.size() != bodies.size()) return true;
  if (bodies_moved_past_half_skin(bodies, lists, skin)) return true;
  return grains_moved_past_half_skin(p, lists, skin);
}

}  // namespace intrude
