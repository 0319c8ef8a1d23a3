#pragma once
// The per-instant statistics of Roth, Han & Jaeger (2021), figures 2d, 3 and 5, from one
// configuration of the grains around a flat-bottomed rod, as the paper's captions define them
// (docs/analysis.md quotes them), and the heave of the far field that a periodic box forces.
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
  // The far field: grains farther than this from the axis (default 2 D, within the box).
  double far_field_radius_m = 0.0;
};

struct PaperStatistics {
  double phi_center, phi_edge;          // a layer d thick centred d below the rod bottom
  double annulus_v_z_m_s, annulus_phi;  // r in [D, 3D/2], depth from annulus_top_depth to the tip (nan above it)
  // Fig. 5a-c: grains at r > D/2 "binned by vertical velocity magnitude": fast |v_z| > v0/10,
  // slow v0/320 < |v_z| <= v0/80; momentum m |v_z| summed, and counted.
  double fast_momentum_kg_m_s, slow_momentum_kg_m_s;
  double fast_count, slow_count;
  double mean_moving_momentum_kg_m_s;  // r > D/2 and |v_z| > v0/320: sum m |v_z| / count
  // Fig. 5d: "the mass of all grains moving with an upward velocity of at least v0/320".
  double moving_mass_kg;
  // The same bins by speed |v| with momentum m |v| (the earlier reading of the captions).
  double fast_momentum_speed_kg_m_s, slow_momentum_speed_kg_m_s;
  double fast_count_speed, slow_count_speed;
  double moving_mass_speed_kg;         // every grain with |v| > v0/320
  // The far field (r > far_field_radius): the mean v_z of its surface layer (grains whose top
  // is within 2 d of the settled surface or above it), and its mass moving up faster than v0/320.
  double far_surface_v_z_m_s;
  double far_moving_mass_kg;
};

PaperStatistics paper_statistics(const Particles& grains, const Domain& domain, const StatisticsGeometry& geometry,
                                 double tip_z_m, double v0_m_s);

}  // namespace intrude
