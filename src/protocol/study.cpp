#include "protocol/study.hpp"

#include <memory>

#include "protocol/study_stages.hpp"

namespace intrude {

bool run_study_stages(const Scenario& sc, const StudyFingerprints& fp, const StudyOptions& o) {
  auto stages = [&](auto study) {
    study->read_resume_points();
    study->prepare_bed();
    study->write_summary();
    if (study->prepare_only()) return false;
    study->run_all();
    return study->write_summary();
  };
  if (sc.contact.law == ContactLawKind::hertz_history) return stages(std::make_unique<Study<HertzHistoryLaw>>(sc, fp, o));
  return stages(std::make_unique<Study<HertzMindlinLaw>>(sc, fp, o));
}

}  // namespace intrude
