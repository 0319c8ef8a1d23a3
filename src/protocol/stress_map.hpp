#pragma once
// The stress map of a plate or a mesh moved along a path (docs/rft.md): per patch of its faces
// (geometry/plate_patches.hpp) or per facet (geometry/mesh_patches.hpp) and per window, the mean force of the grains on the patch over
// the window's steps, with where the patch was and how it moved at the window's end. The
// windows are the second halves of the path's segments, the "steady" means of the path
// analysis, so that the local map and the plate-level one read the same rows.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/probe.hpp"
#include "geometry/surface_patches.hpp"

namespace intrude {

struct StressWindow {
  std::size_t segment = 0;          // of the path
  double from_s = 0.0, to_s = 0.0;  // the engine's time
  std::uint64_t steps = 0;
  std::vector<Vec3> force_N;        // per patch, the mean over the steps
  std::vector<Vec3> torque_N_m;     // per patch, about the reference point, from the contact points
  std::vector<double> contacts;     // per patch, the mean count
  // The plate at the window's last step.
  Vec3 origin, side_axis, axis, velocity, angular_velocity;
};

class StressMapProbe : public Probe {
 public:
  // windows: (from, to] of the engine's time, one per segment of the path, in order; dt the
  // time step (a window closes at its last step: the engine's time is step times dt).
  StressMapProbe(std::size_t body, SurfacePatches patches, std::vector<std::pair<double, double>> windows, double dt);

  ProbeReads reads() const override { return ProbeReads::bodies; }
  void sample(const StateView& s) override;

  const SurfacePatches& patches() const { return patches_; }
  const std::vector<StressWindow>& done() const { return done_; }

  // For a run checkpoint (protocol/stage_codecs.hpp): the closed windows and the open one's sums.
  std::vector<double> state() const;
  void restore(const std::vector<double>& state, const std::string& name);

 private:
  std::size_t body_;
  SurfacePatches patches_;
  std::vector<std::pair<double, double>> windows_;
  double dt_;
  std::size_t next_ = 0;  // the window being summed
  StressWindow open_;
  std::vector<StressWindow> done_;
};

// stress_map.csv: one line per window and patch (docs/analysis-files.md); a window is named by
// its segment of the path.
std::string stress_map_csv(const StressMapProbe& probe, double surface_z_m);
// One window's patches as a VTU surface with the stresses as cell data.
std::string stress_map_vtu(const StressMapProbe& probe, std::size_t window);

}  // namespace intrude
