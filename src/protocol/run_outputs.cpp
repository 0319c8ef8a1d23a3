#include "protocol/run_outputs.hpp"

#include <fmt/format.h>

#include <cmath>

#include "geometry/orientation.hpp"

namespace intrude {

std::string force_csv(const std::vector<ForceSample>& samples) {
  std::string out =
      "time_s,depth_m,tip_z_m,force_x_N,force_y_N,force_z_N,torque_x_Nm,torque_y_Nm,torque_z_Nm,contacts,speed_m_s,x_m,y_m,"
      "z_m,v_x_m_s,v_y_m_s,v_z_m_s,omega_x_rad_s,omega_y_rad_s,omega_z_rad_s,q_w,q_x,q_y,q_z\n";
  for (const auto& s : samples) {
    const Quaternion q = orientation_quaternion(s.own_x, s.own_z);
    out += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.4g},{:.9g},{:.12g},{:.12g},{:.12g},"
                       "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.12g},{:.12g},{:.12g},{:.12g}\n",
                       s.time_s, s.depth_m, s.tip_z_m, s.force_N.x, s.force_N.y, s.force_N.z, s.torque_N_m.x, s.torque_N_m.y,
                       s.torque_N_m.z, s.contacts, s.speed_m_s, s.position_m.x, s.position_m.y, s.position_m.z, s.velocity_m_s.x,
                       s.velocity_m_s.y, s.velocity_m_s.z, s.angular_velocity_rad_s.x, s.angular_velocity_rad_s.y,
                       s.angular_velocity_rad_s.z, q.w, q.x, q.y, q.z);
  }
  return out;
}

std::string preparation_csv(const std::vector<PreparationRow>& rows, std::span<const char* const> stage_names) {
  std::string out = "time_s,stage,n_grains,rms_speed_m_s,kinetic_energy_per_grain_mgd,stiffness_factor,timestep_s\n";
  for (const PreparationRow& r : rows) {
    const char* stage = r.stage < stage_names.size() ? stage_names[r.stage] : "?";
    out += fmt::format("{:.9g},{},{},{:.6g},{:.6g},{:.6g},{:.6g}\n", r.time_s, stage, r.n_grains, r.rms_speed_m_s,
                       r.kinetic_energy_per_grain, r.stiffness_factor, r.timestep_s);
  }
  return out;
}

std::string statistics_csv(const std::vector<StatisticsRow>& rows) {
  std::string out =
      "time_s,depth_m,t_tilde,phi_center,phi_edge,annulus_v_z_m_s,annulus_phi,fast_momentum_kg_m_s,fast_count,"
      "slow_momentum_kg_m_s,slow_count,mean_moving_momentum_kg_m_s,moving_mass_kg,fast_momentum_speed_kg_m_s,"
      "fast_count_speed,slow_momentum_speed_kg_m_s,slow_count_speed,moving_mass_speed_kg,far_surface_v_z_m_s,"
      "far_moving_mass_kg\n";
  for (const auto& r : rows) {
    const PaperStatistics& s = r.statistics;
    out += fmt::format("{:.9g},{:.9g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:g},{:.6g},{:g},{:.6g},{:.6g},{:.6g},{:g},{:.6g},"
                       "{:g},{:.6g},{:.6g},{:.6g}\n",
                       r.time_s, r.depth_m, r.t_tilde, s.phi_center, s.phi_edge, s.annulus_v_z_m_s, s.annulus_phi,
                       s.fast_momentum_kg_m_s, s.fast_count, s.slow_momentum_kg_m_s, s.slow_count,
                       s.mean_moving_momentum_kg_m_s, s.moving_mass_kg, s.fast_momentum_speed_kg_m_s, s.fast_count_speed,
                       s.slow_momentum_speed_kg_m_s, s.slow_count_speed, s.moving_mass_speed_kg, s.far_surface_v_z_m_s,
                       s.far_moving_mass_kg);
  }
  return out;
}

std::string field_csv(const MeridianField& f, double surface_z) {
  std::string out = "r_m,depth_m,phi,v_r_m_s,v_z_m_s,v_theta_m_s,speed_m_s\n";
  // Depth outer, increasing: heights from the top of the grid down.
  for (std::size_t jj = f.grid.n_z; jj-- > 0;) {
    for (std::size_t k = 0; k < f.grid.n_r; ++k) {
      const RegionSums& c = f.at(jj, k);
      const double vr = c.velocity_r(), vz = c.velocity_z(), vt = c.velocity_theta();
      out += fmt::format("{:.6g},{:.6g},{:.5g},{:.5g},{:.5g},{:.5g},{:.5g}\n", f.grid.r_center(k), surface_z - f.grid.z_center(jj),
                         c.packing_fraction(), vr, vz, vt, std::sqrt(vr * vr + vz * vz + vt * vt));
    }
  }
  return out;
}

std::string slice_csv(const std::vector<SliceGrain>& grains) {
  std::string out = "x_m,depth_m,section_radius_m,speed_m_s\n";
  for (const auto& g : grains) out += fmt::format("{:.6g},{:.6g},{:.5g},{:.5g}\n", g.x_m, g.depth_m, g.section_radius_m, g.speed_m_s);
  return out;
}

std::string field_file_name(double t_tilde) { return fmt::format("field_t{:.2f}.csv", t_tilde); }
std::string slice_file_name(double t_tilde) { return fmt::format("slice_t{:.2f}.csv", t_tilde); }

std::string frames_index_csv(const std::vector<FieldFrame>& frames) {
  std::string out = "t_tilde,time_s,tip_depth_m\n";
  for (const auto& f : frames) out += fmt::format("{:.4g},{:.9g},{:.6g}\n", f.t_tilde, f.time_s, f.tip_depth_m);
  return out;
}

}  // namespace intrude
