#pragma once
// In-situ observers. The engine calls each probe every `every` steps with a read-only view of
// the state, so analysis can sample fields without the run storing frames.
#include <cstdint>
#include <span>
#include <stdexcept>

#include "core/particles.hpp"
#include "geometry/body.hpp"

namespace intrude {

struct BodyLoad {
  Vec3 force;         // force the grains exert on the body, N
  Vec3 torque;        // about the body's origin, N m
  std::uint32_t contacts = 0;
};

// One grain touching the recorded body (Engine::record_contacts_of) at the last force
// evaluation: the contact point on the body's surface, the surface's unit normal there (towards
// the grain) and the force the grain exerts on the body.
struct BodyContactRecord {
  Vec3 point, normal, force_on_body_N;
};

// Grains whose step is not yet complete: within Engine::run the second half kick of a step is
// carried over into the next step's first (one pass over the grains instead of two). complete()
// applies it and returns the grains as the step left them.
class PendingGrains {
 public:
  virtual const Particles& complete() = 0;

 protected:
  ~PendingGrains() = default;
};

// What a probe sees after a step: the bodies and their loads always, the grains as the probe
// declared (Probe::reads). Grains still pending are completed on the first read, so a probe
// that reads them on only some steps costs a pass over the grains only on those.
class StateView {
 public:
  // Grains complete as they are.
  StateView(const Particles& grains, std::span<const Body> bodies_in, std::span<const BodyLoad> body_loads_in, double time,
            std::uint64_t step_in)
      : bodies(bodies_in), body_loads(body_loads_in), time_s(time), step(step_in), complete_(&grains) {}
  // Grains that `pending` completes when first read; null for a probe that reads no grains.
  StateView(PendingGrains* pending, std::span<const Body> bodies_in, std::span<const BodyLoad> body_loads_in, double time,
            std::uint64_t step_in)
      : bodies(bodies_in), body_loads(body_loads_in), time_s(time), step(step_in), pending_(pending) {}
  // The grains; a logic_error for a probe that declared it reads none.
  const Particles& particles() const;

  std::span<const Body> bodies;
  std::span<const BodyLoad> body_loads;
  double time_s;
  std::uint64_t step;
  // The recorded body's contacts (empty unless one is recorded), in an order that does not
  // depend on the thread count.
  std::span<const BodyContactRecord> body_contacts;

 private:
  const Particles* complete_ = nullptr;
  PendingGrains* pending_ = nullptr;
};

enum class ProbeReads : std::uint8_t {
  bodies,  // the bodies and their loads only
  grains,  // the grains too
};

class Probe {
 public:
  virtual ~Probe() = default;
  virtual ProbeReads reads() const = 0;
  virtual void sample(const StateView& state) = 0;
};

inline const Particles& StateView::particles() const {
  if (complete_ != nullptr) return *complete_;
  if (pending_ == nullptr) throw std::logic_error("a probe read the grains after declaring that it reads only the bodies");
  return pending_->complete();
}

struct ProbeSchedule {
  Probe* probe;
  std::uint64_t every;  // steps
};

}  // namespace intrude
