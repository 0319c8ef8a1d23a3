#pragma once
// The study's stages as one class per contact law (protocol/study.hpp gives their order):
// the preparation in study_prepare.cpp, the runs and the summary in study_runs.cpp. Internal to
// protocol: the public entry is run_study_stages().
#include <filesystem>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "io/bed_checkpoint.hpp"
#include "io/run_checkpoint.hpp"
#include "protocol/analysis_probes.hpp"
#include "protocol/intrusion.hpp"
#include "protocol/pour.hpp"
#include "protocol/realizations.hpp"
#include "protocol/stress_map.hpp"
#include "protocol/study.hpp"

namespace intrude {

template <class Law>
class Study {
 public:
  using History = typename Law::History;

  Study(const Scenario& sc, const StudyFingerprints& fp, const StudyOptions& o);
  void read_resume_points();
  void prepare_bed();
  bool prepare_only() const { return o_.prepare_only; }
  void run_all();
  bool write_summary() const;

 private:
  void check_materials(const Particles& grains) const;
  // With a run's own time step (intruder.timesteps) where given, else run.timestep; an
  // intrusion's engine with the scenario's resting grains (run.rest_speed).
  enum class EngineFor { preparation, intrusion };
  Engine<Law> restored_engine(Particles grains, const std::vector<Body>& with_bodies, const SavedContacts<History>& contacts,
                              std::uint64_t step, std::optional<double> timestep_s = std::nullopt,
                              EngineFor use = EngineFor::preparation) const;
  std::function<void(const RunCheckpoint<History>&)> belongs(const std::string& fingerprint, RunStage stage, double v0) const;
  // Over ranks, rank 0 alone writes; the others wait for it where they read what it wrote.
  bool writes() const;
  void wait_for_writer() const;
  bool split() const;  // the runs' grains split over more than one rank
  bool finished(const std::string& dir) const { return std::filesystem::exists(o_.out / dir / "run.json") && std::filesystem::exists(o_.out / dir / "force.csv"); }
  void write_bed_outputs(const BedProfile& profile, double prep_wall, nlohmann::json bed_json);
  void prepare_from_file();
  void prepare_by_rain();
  void prepare_by_lattice();
  void run_speed(std::size_t k);
  void write_snapshot(const std::filesystem::path& dir, double depth, const StateView& state) const;
  void write_snapshot_collections(const std::filesystem::path& dir) const;
  void write_stress_map(const std::filesystem::path& dir, const StressMapProbe& stress) const;
  void write_run_outputs(const PlannedRun& plan, const IntrusionResult& r, const StatisticsProbe& statistics,
                         const FieldProbe& fields, double wall,
                         const std::vector<double>& own_grains_per_rank) const;

  const Scenario& sc_;
  const StudyFingerprints& fp_;
  const StudyOptions& o_;
  const StudyReporter& say_;
  Container container_;
  std::vector<Body> bodies_;
  std::size_t intruder_index_ = 0;
  EngineSettings settings_;
  std::vector<PlannedRun> all_runs_, runs_;
  std::filesystem::path bed_path_, prepare_path_;
  BedCheckpoint<History> bed_;
  bool have_bed_ = false;
  std::vector<std::optional<RunCheckpoint<History>>> run_resume_;
  std::optional<RunCheckpoint<History>> prepare_resume_;
  std::size_t n_grains_ = 0;
  double bed_mass_kg_ = 0.0;
  std::string bed_checksum_;  // bed.checkpoint's stored checksum, in hex: which bed every run started from
  int jobs_ = 1, threads_per_job_ = 1;
  std::mutex print_;
};

}  // namespace intrude
