#pragma once
// Resting grains (run.rest_speed, off by default): far from the intruder and from anything
// that moves, a settled bed's grains are held still, and the force loop skips the pairs
// between two of them. It is Lethe's adaptive sparse contacts in its simplest form, an
// approximation that must be validated against full runs (docs/rest-zones.md).
//
// The rule, from the state alone (so a run restored from a checkpoint classifies as the
// uninterrupted one did, on any thread count): the box is cut into cubes of `buffer_m`; a
// cube is lively if its grains' mean |v|² + |ω r|² exceeds speed_m_s² or if it lies within
// buffer_m of an intruder (every body but the container's walls); a grain rests unless
// its cube or one of the 26 around it is lively, and it touches something. So every grain
// within buffer_m of a lively cube or an intruder moves, and so does every grain in flight.
// A resting grain's velocity and spin are set to zero, so that it neither drifts nor advances
// a spring; the grains beside it feel it as a still grain.
#include <cstdint>
#include <span>
#include <vector>

#include "core/domain.hpp"
#include "core/particles.hpp"
#include "geometry/body.hpp"

namespace intrude {

struct RestSettings {
  double speed_m_s = 0.0;  // 0: off, every grain moves
  double buffer_m = 0.0;
  bool on() const { return speed_m_s > 0.0; }
};

// The cubes' scratch, kept between classifications.
struct RestCubes {
  std::vector<double> sum2;           // the grains' |v|² + |ω r|², summed
  std::vector<std::uint32_t> count;   // grains
  std::vector<std::uint8_t> lively, awake;
};

// resting[i] = 1 where grain i rests (zeroing its velocity and spin), 0 where it moves;
// returns how many rest. touching[i]: grain i touches another grain or a body; one that
// touches nothing is in flight (just inserted, thrown up, or a rattler in its cage) and never
// rests, or it would hang where it is.
std::size_t classify_resting(Particles& particles, std::span<const Body> bodies, const Domain& domain, const RestSettings& rest,
                             std::span<const std::uint8_t> touching, RestCubes& cubes, std::vector<std::uint8_t>& resting);

}  // namespace intrude
