#pragma once
// A prescribed rigid-body motion: the velocity and the angular velocity given at knots in time,
// linear in between (LIGGGHTS's fix move/mesh and DEM-Engine's per-step velocity functions
// do the same job). The displacement is the exact integral of that piecewise-linear velocity,
// so a body placed by it is where the table says to rounding, however many steps it took.
// Past the last knot the last velocity holds.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "core/vec3.hpp"

namespace intrude {

struct PathKnot {
  double time_s = 0.0;
  Vec3 velocity_m_s;
  Vec3 angular_velocity_rad_s;  // about the body's reference point (Body::origin)
};

// The extent of a displacement over the path: per component, its least and greatest value.
struct PathExtent {
  Vec3 low, high;
};

class BodyPath {
 public:
  BodyPath() = default;
  // The knots' times start at 0 and increase strictly (io/path_table checks the user's table).
  explicit BodyPath(std::vector<PathKnot> knots) : knots_(std::move(knots)) {
    displacement_at_knot_.assign(knots_.size(), Vec3{});
    for (std::size_t k = 1; k < knots_.size(); ++k) {
      const double dt = knots_[k].time_s - knots_[k - 1].time_s;
      displacement_at_knot_[k] = displacement_at_knot_[k - 1] + (knots_[k - 1].velocity_m_s + knots_[k].velocity_m_s) * (0.5 * dt);
    }
  }

  bool empty() const { return knots_.empty(); }
  const std::vector<PathKnot>& knots() const { return knots_; }
  double duration_s() const { return knots_.empty() ? 0.0 : knots_.back().time_s; }

  Vec3 velocity(double t) const { return interpolate(t, &PathKnot::velocity_m_s); }
  Vec3 angular_velocity(double t) const { return interpolate(t, &PathKnot::angular_velocity_rad_s); }

  // The integral of the velocity from 0 to t.
  Vec3 displacement(double t) const {
    if (knots_.empty()) return {};
    if (t <= 0.0) return knots_.front().velocity_m_s * t;
    const std::size_t k = segment(t);
    const double tau = t - knots_[k].time_s;
    if (k + 1 == knots_.size()) return displacement_at_knot_[k] + knots_[k].velocity_m_s * tau;
    const double span = knots_[k + 1].time_s - knots_[k].time_s;
    const Vec3 slope = (knots_[k + 1].velocity_m_s - knots_[k].velocity_m_s) * (1.0 / span);
    return displacement_at_knot_[k] + knots_[k].velocity_m_s * tau + slope * (0.5 * tau * tau);
  }

  double peak_speed_m_s() const {
    double peak = 0.0;  // linear in between, so the fastest point is a knot
    for (const PathKnot& k : knots_) peak = std::max(peak, norm(k.velocity_m_s));
    return peak;
  }
  double peak_angular_speed_rad_s() const {
    double peak = 0.0;
    for (const PathKnot& k : knots_) peak = std::max(peak, norm(k.angular_velocity_rad_s));
    return peak;
  }

  // Over [0, duration]: each component's displacement is quadratic within a segment, so its
  // extremes are at the knots or where that component of the velocity crosses zero.
  PathExtent extent() const {
    PathExtent e;
    auto include = [&](double t) {
      const Vec3 d = displacement(t);
      e.low = {std::min(e.low.x, d.x), std::min(e.low.y, d.y), std::min(e.low.z, d.z)};
      e.high = {std::max(e.high.x, d.x), std::max(e.high.y, d.y), std::max(e.high.z, d.z)};
    };
    for (std::size_t k = 0; k < knots_.size(); ++k) {
      include(knots_[k].time_s);
      if (k + 1 == knots_.size()) break;
      const Vec3& a = knots_[k].velocity_m_s;
      const Vec3& b = knots_[k + 1].velocity_m_s;
      const double span = knots_[k + 1].time_s - knots_[k].time_s;
      for (auto [va, vb] : {std::pair{a.x, b.x}, std::pair{a.y, b.y}, std::pair{a.z, b.z}}) {
        if ((va < 0.0 && vb > 0.0) || (va > 0.0 && vb < 0.0)) include(knots_[k].time_s + span * va / (va - vb));
      }
    }
    return e;
  }

 private:
  // The knot at or before t (t > 0).
  std::size_t segment(double t) const {
    const auto after = std::upper_bound(knots_.begin(), knots_.end(), t, [](double time, const PathKnot& k) { return time < k.time_s; });
    return static_cast<std::size_t>(after - knots_.begin()) - 1;
  }

  Vec3 interpolate(double t, Vec3 PathKnot::*field) const {
    if (knots_.empty()) return {};
    if (t <= knots_.front().time_s) return knots_.front().*field;
    const std::size_t k = segment(t);
    if (k + 1 == knots_.size()) return knots_[k].*field;
    const double w = (t - knots_[k].time_s) / (knots_[k + 1].time_s - knots_[k].time_s);
    return knots_[k].*field + (knots_[k + 1].*field - knots_[k].*field) * w;
  }

  std::vector<PathKnot> knots_;
  std::vector<Vec3> displacement_at_knot_;
};

// Rotates v by the rotation vector `turn` (axis times angle, rad): Rodrigues' formula.
inline Vec3 rotated(const Vec3& v, const Vec3& turn) {
  const double angle = norm(turn);
  if (angle == 0.0) return v;
  const Vec3 k = turn * (1.0 / angle);
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1.0 - c));
}

}  // namespace intrude
