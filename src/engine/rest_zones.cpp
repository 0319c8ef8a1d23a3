#include "engine/rest_zones.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace intrude {

namespace {

// Cubes at least buffer_m on a side (a periodic side holds a whole number of them), and at
// most kMostCubes of them: a coarser grid only wakes more grains.
constexpr double kMostCubes = 1 << 24;

struct CubeGrid {
  std::array<int, 3> n{1, 1, 1};
  std::array<double, 3> lo{}, inv{};

  CubeGrid(const Domain& domain, double buffer_m) {
    const Vec3 l = domain.length();
    const double lengths[3] = {l.x, l.y, l.z};
    const double los[3] = {domain.lo.x, domain.lo.y, domain.lo.z};
    double side = buffer_m;
    const double volume = std::max(lengths[0], side) * std::max(lengths[1], side) * std::max(lengths[2], side);
    if (volume / (side * side * side) > kMostCubes) side = std::cbrt(volume / kMostCubes);
    for (int d = 0; d < 3; ++d) {
      n[d] = std::max(1, static_cast<int>(std::floor(lengths[d] / side)));
      lo[d] = los[d];
      inv[d] = n[d] / lengths[d];
    }
  }
  std::size_t size() const { return static_cast<std::size_t>(n[0]) * n[1] * n[2]; }
  int along(int d, double c) const { return std::clamp(static_cast<int>(std::floor((c - lo[d]) * inv[d])), 0, n[d] - 1); }
  std::size_t index(int ix, int iy, int iz) const { return (static_cast<std::size_t>(iz) * n[1] + iy) * n[0] + ix; }
  std::size_t of(double x, double y, double z) const { return index(along(0, x), along(1, y), along(2, z)); }
  Vec3 centre(int ix, int iy, int iz) const {
    return {lo[0] + (ix + 0.5) / inv[0], lo[1] + (iy + 0.5) / inv[1], lo[2] + (iz + 0.5) / inv[2]};
  }
};

bool is_intruder(const Body& b) { return b.shape != BodyShape::plane && b.shape != BodyShape::cylinder_inside; }

}  // namespace

std::size_t classify_resting(Particles& p, std::span<const Body> bodies, const Domain& domain, const RestSettings& rest,
                             std::span<const std::uint8_t> touching, RestCubes& cubes, std::vector<std::uint8_t>& resting) {
  const std::size_t n = p.size();
  const CubeGrid grid(domain, rest.buffer_m);
  // A cube's mean squared speed, so that one rattler in its cage does not keep the grains
  // around it awake.
  cubes.sum2.assign(grid.size(), 0.0);
  cubes.count.assign(grid.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const GrainMotion& m = p.motion[i];
    const double r = m.radius;
    const std::size_t c = grid.of(p.x[i], p.y[i], p.z[i]);
    cubes.sum2[c] += m.vx * m.vx + m.vy * m.vy + m.vz * m.vz + r * r * (m.wx * m.wx + m.wy * m.wy + m.wz * m.wz);
    ++cubes.count[c];
  }
  const double speed2 = rest.speed_m_s * rest.speed_m_s;
  cubes.lively.assign(grid.size(), 0);
  for (std::size_t c = 0; c < grid.size(); ++c) cubes.lively[c] = cubes.sum2[c] > speed2 * cubes.count[c] ? 1 : 0;
  // A cube within buffer_m of an intruder: its centre within buffer_m plus half its diagonal.
  const double half_diagonal = 0.5 * std::sqrt(1.0 / (grid.inv[0] * grid.inv[0]) + 1.0 / (grid.inv[1] * grid.inv[1]) +
                                               1.0 / (grid.inv[2] * grid.inv[2]));
  const MinimumImage image = domain.minimum_image();
  for (const Body& b : bodies) {
    if (!is_intruder(b)) continue;
    for (int iz = 0; iz < grid.n[2]; ++iz) {
      for (int iy = 0; iy < grid.n[1]; ++iy) {
        for (int ix = 0; ix < grid.n[0]; ++ix) {
          const Vec3 c = grid.centre(ix, iy, iz);
          // Inside the body the distance is negative: also near it.
          if (b.closest(image(c - b.origin) + b.origin).distance < rest.buffer_m + half_diagonal) {
            cubes.lively[grid.index(ix, iy, iz)] = 1;
          }
        }
      }
    }
  }
  // Awake: lively, or beside a lively cube (across a periodic side too).
  cubes.awake.assign(grid.size(), 0);
  auto neighbour = [&](int d, int c, int step, int& out) {
    out = c + step;
    if (out >= 0 && out < grid.n[d]) return true;
    if (!domain.periodic[static_cast<std::size_t>(d)]) return false;
    out = (out + grid.n[d]) % grid.n[d];
    return true;
  };
  for (int iz = 0; iz < grid.n[2]; ++iz) {
    for (int iy = 0; iy < grid.n[1]; ++iy) {
      for (int ix = 0; ix < grid.n[0]; ++ix) {
        if (!cubes.lively[grid.index(ix, iy, iz)]) continue;
        for (int dz = -1; dz <= 1; ++dz) {
          int jz;
          if (!neighbour(2, iz, dz, jz)) continue;
          for (int dy = -1; dy <= 1; ++dy) {
            int jy;
            if (!neighbour(1, iy, dy, jy)) continue;
            for (int dx = -1; dx <= 1; ++dx) {
              int jx;
              if (neighbour(0, ix, dx, jx)) cubes.awake[grid.index(jx, jy, jz)] = 1;
            }
          }
        }
      }
    }
  }
  resting.resize(n);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool rests = touching[i] && !cubes.awake[grid.of(p.x[i], p.y[i], p.z[i])];
    resting[i] = rests ? 1 : 0;
    if (rests) {
      GrainMotion& m = p.motion[i];
      m.vx = m.vy = m.vz = 0.0;
      m.wx = m.wy = m.wz = 0.0;
      ++count;
    }
  }
  return count;
}

}  // namespace intrude
