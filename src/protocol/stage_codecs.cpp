#include "protocol/stage_codecs.hpp"

#include <utility>

#include "io/byte_codec.hpp"

namespace intrude {

std::string encode_settle_state(const SettleState& st, double wall_s) {
  ByteWriter w;
  w.value(st.fall_time_s);
  w.value(st.energy.min_energy_J);
  w.value(st.energy.peak_kinetic_J);
  w.array(st.log);
  w.value(wall_s);
  return w.out;
}

SettleState decode_settle_state(const std::string& payload, const std::string& name, double& wall_s) {
  ByteReader r(payload, name);
  SettleState st;
  st.fall_time_s = r.value<double>();
  st.energy.min_energy_J = r.value<double>();
  st.energy.peak_kinetic_J = r.value<double>();
  st.log = r.array<PreparationRow>();
  wall_s = r.value<double>();
  if (!r.at_end()) r.fail("its preparation state has trailing bytes");
  return st;
}

std::string encode_rain_state(const RainState& st, double wall_s) {
  ByteWriter w;
  w.value(static_cast<std::uint8_t>(st.stage));
  w.value(st.batches);
  w.value(st.deposit_chunks);
  w.value(st.engine_start_s);
  w.value(st.stage_start_s);
  w.value(st.phase.stiffness_factor);
  w.value(st.phase.friction);
  w.value(st.phase.timestep_s);
  w.value(st.energy.min_energy_J);
  w.value(st.energy.peak_kinetic_J);
  w.value(st.relax_peak_rms_m_s);
  w.array(st.log);
  w.value(wall_s);
  return w.out;
}

RainState decode_rain_state(const std::string& payload, const std::string& name, double& wall_s) {
  ByteReader r(payload, name);
  RainState st;
  const auto stage = r.value<std::uint8_t>();
  if (stage > static_cast<std::uint8_t>(RainStage::soft_quench)) r.fail("its rain stage is unknown");
  st.stage = static_cast<RainStage>(stage);
  st.batches = r.value<std::uint64_t>();
  st.deposit_chunks = r.value<std::uint64_t>();
  st.engine_start_s = r.value<double>();
  st.stage_start_s = r.value<double>();
  st.phase.stiffness_factor = r.value<double>();
  st.phase.friction = r.value<double>();
  st.phase.timestep_s = r.value<double>();
  st.energy.min_energy_J = r.value<double>();
  st.energy.peak_kinetic_J = r.value<double>();
  st.relax_peak_rms_m_s = r.value<double>();
  st.log = r.array<PreparationRow>();
  wall_s = r.value<double>();
  if (!r.at_end()) r.fail("its preparation state has trailing bytes");
  if (!(st.phase.timestep_s > 0.0 && st.phase.stiffness_factor > 0.0 && st.phase.stiffness_factor <= 1.0)) {
    r.fail("its preparation phase is inconsistent");
  }
  return st;
}

std::string encode_intrusion_state(const IntrusionState& st, const StatisticsProbe& statistics, const FieldProbe& fields,
                                   const StressMapProbe* stress, double wall_s) {
  ByteWriter w;
  w.value(st.start_tip_z_m);
  w.value(st.start_step);
  w.value(st.total_steps);
  w.value(st.done);
  w.value(st.sums);
  w.array(st.samples);
  w.value(st.snapshots_next);
  w.value(st.stop.peak_speed_m_s);
  w.value(st.stop.stopped);
  w.value(st.stop.stop_time_s);
  w.value(st.stop.stop_depth_m);
  w.array(statistics.rows);
  w.value<std::uint64_t>(statistics.next_index());
  w.value<std::uint64_t>(fields.frames.size());
  for (const FieldFrame& f : fields.frames) {
    w.value(f.t_tilde);
    w.value(f.time_s);
    w.value(f.tip_depth_m);
    w.value(f.field.grid);
    w.array(f.field.cells);
    w.array(f.slice);
  }
  w.value<std::uint64_t>(fields.next_index());
  w.array(stress ? stress->state() : std::vector<double>{});
  w.value(wall_s);
  return w.out;
}

IntrusionState decode_intrusion_state(const std::string& payload, const std::string& name, StatisticsProbe& statistics,
                                      FieldProbe& fields, std::vector<double>& stress_state, double& wall_s) {
  ByteReader r(payload, name);
  IntrusionState st;
  st.start_tip_z_m = r.value<double>();
  st.start_step = r.value<std::uint64_t>();
  st.total_steps = r.value<std::uint64_t>();
  st.done = r.value<std::uint64_t>();
  st.sums = r.value<LoadSums>();
  st.samples = r.array<ForceSample>();
  st.snapshots_next = r.value<std::uint64_t>();
  st.stop.peak_speed_m_s = r.value<double>();
  st.stop.stopped = r.value<std::uint8_t>();
  if (st.stop.stopped > 1) r.fail("its stop flag is neither 0 nor 1");
  st.stop.stop_time_s = r.value<double>();
  st.stop.stop_depth_m = r.value<double>();
  statistics.rows = r.array<StatisticsRow>();
  statistics.resume_at(static_cast<std::size_t>(r.value<std::uint64_t>()));
  const auto n_frames = r.value<std::uint64_t>();
  if (n_frames > 100000) r.fail("it holds an implausible number of field frames");
  fields.frames.clear();
  for (std::uint64_t k = 0; k < n_frames; ++k) {
    FieldFrame f{};
    f.t_tilde = r.value<double>();
    f.time_s = r.value<double>();
    f.tip_depth_m = r.value<double>();
    f.field.grid = r.value<MeridianGrid>();
    f.field.cells = r.array<RegionSums>();
    f.slice = r.array<SliceGrain>();
    if (f.field.cells.size() != f.field.grid.n_r * f.field.grid.n_z) r.fail("a field frame does not fill its grid");
    fields.frames.push_back(std::move(f));
  }
  fields.resume_at(static_cast<std::size_t>(r.value<std::uint64_t>()));
  stress_state = r.array<double>();
  wall_s = r.value<double>();
  if (!r.at_end()) r.fail("its intrusion state has trailing bytes");
  if (st.done > st.total_steps || st.done == 0) r.fail("its step counters are inconsistent");
  return st;
}

}  // namespace intrude
