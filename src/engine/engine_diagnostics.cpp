// Diagnostics: the messages of the instability guards, naming step, time, grain and hint.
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
#include "engine/ordered_gather.hpp"
#include "engine/screen_pairs.hpp"
#include "engine/timestep.hpp"

namespace intrude {

template <class Law>
void Engine<Law>::fail(const std::string& what) const {
  const std::string hint = settings_.instability_hint.empty() ? "reduce the time step or raise the contact stiffness"
                                                              : settings_.instability_hint;
  throw RunError(fmt::format("unstable at step {} (t = {:.9g} s): {}; hint: {}", step_, time_, what, hint));
}

namespace {

// The grain a failed check names: the lowest id among the offending grains, a non-finite one
// before one that merely left (it is the cause more often), so the message does not depend on
// the sort, the threads or the ranks.
struct BadGrain {
  std::uint8_t found = 0, non_finite = 0;
  GrainId id = 0;
  double x, y, z, vx, vy, vz, wx, wy, wz;

  bool outranks(const BadGrain& other) const {
    return found && (!other.found || (non_finite && !other.non_finite) || (non_finite == other.non_finite && id < other.id));
  }
};

}  // namespace

template <class Law>
void Engine<Law>::report_bad_grain(const char* where) const {
  const Particles& p = particles_;
  const auto& c = settings_.containment;
  BadGrain worst;
  const bool split = decomposition_.split;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (split && decomposition_.ghost[i]) continue;  // its owner names it
    const bool nf = !(std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.z[i]) && std::isfinite(p.motion[i].vx) &&
                      std::isfinite(p.motion[i].vy) && std::isfinite(p.motion[i].vz) && std::isfinite(p.motion[i].wx) &&
                      std::isfinite(p.motion[i].wy) && std::isfinite(p.motion[i].wz));
    const double ax = p.x[i] - c.axis_x, ay = p.y[i] - c.axis_y;
    const bool out = (c.bounded[0] && (p.x[i] < c.lo.x || p.x[i] > c.hi.x)) ||
                     (c.bounded[1] && (p.y[i] < c.lo.y || p.y[i] > c.hi.y)) ||
                     (c.bounded[2] && (p.z[i] < c.lo.z || p.z[i] > c.hi.z)) ||
                     (c.radius > 0.0 && ax * ax + ay * ay > c.radius * c.radius);
    if (!nf && !out) continue;
    const GrainMotion& m = p.motion[i];
    const BadGrain g{1, static_cast<std::uint8_t>(nf ? 1 : 0), p.id[i], p.x[i], p.y[i], p.z[i], m.vx, m.vy, m.vz, m.wx, m.wy, m.wz};
    if (g.outranks(worst)) worst = g;
  }
  if (split) {
    // Every rank's candidate to every rank, folded in rank order: the same grain everywhere.
    Exchange& exchange = *decomposition_.exchange;
    const Bytes mine = bytes_of_records(std::span<const BadGrain>(&worst, 1));
    for (const Bytes& theirs : exchange.all_to_all(std::vector<Bytes>(static_cast<std::size_t>(exchange.size()), mine))) {
      const BadGrain g = records_of_bytes<BadGrain>(theirs).at(0);
      if (g.outranks(worst)) worst = g;
    }
  }
  if (!worst.found) fail(fmt::format("a grain's {} check failed but no grain is at fault", where));
  const BadGrain& g = worst;
  if (g.non_finite) {
    fail(fmt::format("grain {} has a non-finite position or velocity (x = ({:g}, {:g}, {:g}) m, v = ({:g}, {:g}, {:g}) m/s, "
                     "w = ({:g}, {:g}, {:g}) rad/s)",
                     g.id, g.x, g.y, g.z, g.vx, g.vy, g.vz, g.wx, g.wy, g.wz));
  }
  fail(fmt::format("grain {} left the container (centre at ({:.6g}, {:.6g}, {:.6g}) m, speed {:.3g} m/s)", g.id, g.x, g.y, g.z,
                   norm(Vec3{g.vx, g.vy, g.vz})));
}

template <class Law>
void Engine<Law>::report_deep_overlap() const {
  const Particles& p = particles_;
  double worst = -1.0;
  GrainId a = 0, b = 0;  // the deepest pair's grain ids (a lower), or a grain and a body
  bool with_body = false;
  std::size_t body = 0;
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = near_.offsets[i]; k < near_.offsets[i + 1]; ++k) {
      const std::uint32_t j = near_.other[k];
      const double r = norm(domain_.displacement(p.position(i), p.position(j)));
      const double sum = p.radius[i] + p.radius[j];
      const double f = (sum - r) / sum;
      const GrainId lo = std::min(p.id[i], p.id[j]), hi = std::max(p.id[i], p.id[j]);
      if (f > worst || (f == worst && !with_body && (lo < a || (lo == a && hi < b)))) {
        worst = f;
        a = lo;
        b = hi;
        with_body = false;
      }
    }
    for (std::uint32_t k = lists_.body_offsets[i]; k < lists_.body_offsets[i + 1]; ++k) {
      const SurfacePoint s = bodies_[lists_.body_index[k]].closest(p.position(i));
      const double f = (p.radius[i] - s.distance) / (2.0 * p.radius[i]);
      if (f > worst) {
        worst = f;
        a = p.id[i];
        body = lists_.body_index[k];
        with_body = true;
      }
    }
  }
  const double limit = 100.0 * settings_.max_overlap_fraction;
  if (!with_body) {
    fail(fmt::format("grains {} and {} overlap by {:.3g}% of their mean diameter (limit {:g}%)", a, b, 100.0 * worst, limit));
  }
  fail(fmt::format("grain {} overlaps body {} by {:.3g}% of its diameter (limit {:g}%)", a, body, 100.0 * worst, limit));
}

#define INTRUDE_ENGINE_MEMBERS(L) \
  template void Engine<L>::fail(const std::string& what) const; \
  template void Engine<L>::report_bad_grain(const char* where) const; \
  template void Engine<L>::report_deep_overlap() const;
INTRUDE_ENGINE_MEMBERS(HertzHistoryLaw)
INTRUDE_ENGINE_MEMBERS(HertzMindlinLaw)
#undef INTRUDE_ENGINE_MEMBERS

}  // namespace intrude
