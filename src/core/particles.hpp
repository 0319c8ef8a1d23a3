#pragma once
// Grain storage as a structure of arrays. A grain's index changes when the arrays are re-sorted
// for locality; its id never does. Everything the integrator and the force loop touch per step
// lives here in separate contiguous arrays.
//
// Ghost grains (for the later domain decomposition) will be appended after the local ones;
// today every grain is local.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace intrude {

using GrainId = std::uint32_t;

// A grain's force and torque in one cache line. The force loop adds each contact to both of its
// grains, and the partner is a scattered access: one line per partner, where six arrays cost six
// (docs/performance.md, "One line per grain's load").
struct alignas(64) GrainLoad {
  double fx, fy, fz;  // force, N
  double tx, ty, tz;  // torque, N m
  double unused0, unused1;
};

// A grain's velocity and spin in one cache line, with its radius and mass: what the contact law
// reads of both grains of a pair (one line per partner, where separate arrays cost eight) and
// what the kick updates. The radius and mass are copies of Particles::radius and ::mass, set
// with them in add() and permuted with them; a grain's size never changes.
struct alignas(64) GrainMotion {
  double vx, vy, vz;  // velocity, m/s
  double wx, wy, wz;  // angular velocity, rad/s
  double radius;      // m
  double mass;        // kg
};

struct GrainInit {
  Vec3 position;
  Vec3 velocity;
  Vec3 angular_velocity;
  double radius = 0.0;
  double density = 0.0;
  std::uint8_t material = 0;
};

class Particles {
 public:
  std::vector<double> x, y, z;        // position, m
  std::vector<GrainMotion> motion;    // velocity and spin (and the radius and mass)
  std::vector<GrainLoad> load;        // force and torque
  std::vector<double> radius;         // m
  std::vector<double> mass;           // kg
  std::vector<double> inv_mass;       // 1/kg
  std::vector<double> inv_inertia;    // 1/(kg m^2), solid sphere: I = 2/5 m r^2
  std::vector<GrainId> id;            // stable identity
  std::vector<std::uint8_t> material; // index into the contact-law table

  std::size_t size() const { return id.size(); }

  // Appends a solid sphere; its id is the next free one.
  GrainId add(const GrainInit& g);

  // Reorders every array so that new index k holds the grain that was at order[k], on
  // `threads` threads (the result does not depend on them).
  void permute(std::span<const std::uint32_t> order, int threads = 1);

  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Vec3 velocity(std::size_t i) const { return {motion[i].vx, motion[i].vy, motion[i].vz}; }
  Vec3 angular_velocity(std::size_t i) const { return {motion[i].wx, motion[i].wy, motion[i].wz}; }
  Vec3 force(std::size_t i) const { return {load[i].fx, load[i].fy, load[i].fz}; }
  Vec3 torque(std::size_t i) const { return {load[i].tx, load[i].ty, load[i].tz}; }
  void set_position(std::size_t i, const Vec3& p) { x[i] = p.x; y[i] = p.y; z[i] = p.z; }
  void set_velocity(std::size_t i, const Vec3& v) { motion[i].vx = v.x; motion[i].vy = v.y; motion[i].vz = v.z; }
  void set_angular_velocity(std::size_t i, const Vec3& w) { motion[i].wx = w.x; motion[i].wy = w.y; motion[i].wz = w.z; }

  // For a checkpoint: the next id add() hands out.
  GrainId next_id() const { return next_id_; }
  void set_next_id(GrainId next) { next_id_ = next; }

  // Index of the grain with this id, or size() if absent (linear; for tests and tools).
  std::size_t index_of(GrainId grain_id) const;

 private:
  GrainId next_id_ = 0;
};

}  // namespace intrude
