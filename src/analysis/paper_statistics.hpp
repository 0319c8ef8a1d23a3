#pragma once
// The per-instant statistics of Roth, Han & Jaeger (2021), figures 2d, 3 and 5, from one
// configuration of the grains around a flat-bottomed rod (see docs/analysis-files.md for the
// regions and thresholds).
#include <span>

#include "analysis/coarse_grain.hpp"

namespace intrude {

struct StatisticsGeometry {
  Axis axis;
  double rod_diameter_m;
  double grain_diameter_m;
  double surface_z_m;
  double kernel_width_m;
  double annulus_top_depth_m = 0.005;  // the paper's annulus starts 0.5 cm below the surface
};

struct PaperStatistics {
  double phi_center, phi_edge;          // a layer d thick centred d below the rod bottom
  double annulus_v_z_m_s, annulus_phi;  // r in [D, 3D/2], depth from annulus_top_depth to the tip (nan above it)
  double fast_momentum_kg_m_s, slow_momentum_kg_m_s;  // grains at r > D/2: sum of m |v|
  double fast_count, slow_count;
  double mean_moving_momentum_kg_m_s;  // r > D/2 and v > v0/320: sum m|v| / count
  double moving_mass_kg;               // every grain with v > v0/320
};

PaperStatistics paper_statistics(const Particles& grains, const Domain& domain, const StatisticsGeometry& geometry,
                                 double tip_z_m, double v0_m_s);

}  // namespace intrude
