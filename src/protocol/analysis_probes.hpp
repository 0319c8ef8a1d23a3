#pragma once
// In-situ analysis during an intrusion: the paper's statistics every sample_depth of travel,
// and coarse-grained fields plus a slice of the bed at chosen t~, so a run need not store
// frames. Both are engine probes called every step; they act only when the tip passes their
// next depth.
#include <cstddef>
#include <vector>

#include "analysis/bed_slice.hpp"
#include "analysis/coarse_grain.hpp"
#include "analysis/paper_statistics.hpp"
#include "engine/probe.hpp"
#include "io/scenario.hpp"

namespace intrude {

// Where the intruder's tip is, as a depth below the free surface.
struct TipDepth {
  std::size_t body;
  const IntruderSpec* spec;
  double surface_z_m;
  double tip_z(const StateView& s) const;
  double operator()(const StateView& s) const { return surface_z_m - tip_z(s); }
};

struct StatisticsRow {
  double time_s, depth_m, t_tilde;
  PaperStatistics statistics;
};

class StatisticsProbe : public Probe {
 public:
  StatisticsProbe(TipDepth tip, const Domain& domain, StatisticsGeometry geometry, double v0_m_s, double gravity_m_s2,
                  double sample_depth_m);
  ProbeReads reads() const override { return ProbeReads::grains; }
  void sample(const StateView& s) override;
  std::vector<StatisticsRow> rows;
  // For checkpoints: the next depth index to act at, and its restoration with the rows.
  std::size_t next_index() const { return next_; }
  void resume_at(std::size_t next) { next_ = next; }

 private:
  TipDepth tip_;
  const Domain& domain_;
  StatisticsGeometry geometry_;
  double v0_, t_tilde_per_m_, sample_depth_;
  std::size_t next_ = 0;
};

struct FieldFrame {
  double t_tilde, time_s, tip_depth_m;
  MeridianField field;
  std::vector<SliceGrain> slice;  // grains cut by the plane y = axis
};

class FieldProbe : public Probe {
 public:
  FieldProbe(TipDepth tip, const Domain& domain, Axis axis, MeridianGrid grid, double kernel_width_m, double v0_m_s,
             double gravity_m_s2, double rod_diameter_m, std::vector<double> t_tilde);
  ProbeReads reads() const override { return ProbeReads::grains; }
  void sample(const StateView& s) override;
  std::vector<FieldFrame> frames;
  // For checkpoints: the next t~ index to act at, and its restoration with the frames.
  std::size_t next_index() const { return next_; }
  void resume_at(std::size_t next) { next_ = next; }

 private:
  TipDepth tip_;
  const Domain& domain_;
  Axis axis_;
  MeridianGrid grid_;
  double kernel_width_, t_tilde_per_m_;
  std::vector<double> t_tilde_;
  std::size_t next_ = 0;
};

}  // namespace intrude
