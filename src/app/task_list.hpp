#pragma once
// Use case `intrude run SCENARIO --list`: a study as its list of tasks (CONTRACTS.md, "Studies
// in tasks"), each with its cost, so that a campaign can be cut to fit the time it has.
#include <cstddef>
#include <optional>
#include <string>

#include "io/scenario.hpp"

namespace intrude {

// The engine's rate assumed when no other is given: the roth2021 bed's 2.0 m/s task, 2 cores,
// with the in-situ analysis, measured on 2026-12-21 (issue 27).
inline constexpr double kDefaultGrainStepsPerSecond = 1.64e7;

struct TaskListBed {
  std::size_t n_grains = 0;
  std::optional<double> preparation_wall_s;  // measured, where the bed is already made
};

// One CSV row per planned run, then a "preparation" row and a "total" row. Steps are
// estimated from the start gap and the run's depth (the run adds the height of the highest
// grain under the intruder above the surface, a grain or so); wall times at `grain_steps_per_s`.
std::string task_list_csv(const Scenario& scenario, const TaskListBed& bed, double grain_steps_per_s);

// The bed for the list: from DIR/bed.json where it exists (measured), else the rain's count.
TaskListBed task_list_bed(const Scenario& scenario, const std::string& out_dir);

}  // namespace intrude
