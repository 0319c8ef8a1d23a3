#pragma once
// The CSV files one intrusion run writes (see docs/scenario.md, "Run outputs", and
// docs/analysis-files.md for the columns).
#include <span>
#include <string>
#include <vector>

#include "protocol/analysis_probes.hpp"
#include "protocol/pour.hpp"
#include "protocol/intrusion.hpp"

namespace intrude {

std::string force_csv(const std::vector<ForceSample>& samples);
// DIR/preparation.csv: one row per chunk of the preparation; `stage_names` by stage number.
std::string preparation_csv(const std::vector<PreparationRow>& rows, std::span<const char* const> stage_names);
std::string statistics_csv(const std::vector<StatisticsRow>& rows);
// Cell centres, depth outer and r inner; depth below the surface at surface_z.
std::string field_csv(const MeridianField& field, double surface_z_m);
std::string slice_csv(const std::vector<SliceGrain>& grains);
std::string field_file_name(double t_tilde);
std::string slice_file_name(double t_tilde);
// One row per frame: t_tilde,time_s,tip_depth_m; its files are field_file_name(t_tilde) and
// slice_file_name(t_tilde).
std::string frames_index_csv(const std::vector<FieldFrame>& frames);

}  // namespace intrude
