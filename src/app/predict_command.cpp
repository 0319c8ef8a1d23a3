#include "app/predict_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iostream>

#include "app/analysis_outputs.hpp"
#include "app/model_json.hpp"
#include "app/rft_predict.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace intrude {

namespace {

constexpr double kPi = 3.14159265358979323846;

void require_positive(const char* flag, double v) {
  if (!(v > 0.0 && std::isfinite(v))) throw InputError(flag, fmt::format("{:g}", v), "must be a number > 0");
}

IntruderShapeKind parse_shape(const std::string& s) {
  if (s == "rod") return IntruderShapeKind::rod;
  if (s == "sphere") return IntruderShapeKind::sphere;
  if (s == "cone") return IntruderShapeKind::cone;
  throw InputError("--shape", s, "must be one of \"rod\", \"sphere\", \"cone\"");
}

// One warning line per quantity outside what the model was fitted to.
void warn_outside_range(const IntrusionModel& m, const PredictionQuery& q) {
  const ModelRange& r = m.range;
  auto outside = [](double v, double lo, double hi) { return v < lo * (1 - 1e-9) || v > hi * (1 + 1e-9); };
  if (outside(q.speed_m_s, r.speed_min_m_s, r.speed_max_m_s)) {
    std::cerr << fmt::format("intrude: warning: --speed {:g} m/s lies outside the fitted speeds [{:g}, {:g}] m/s\n", q.speed_m_s,
                             r.speed_min_m_s, r.speed_max_m_s);
  }
  if (outside(q.diameter_m, r.diameter_min_m, r.diameter_max_m)) {
    std::cerr << fmt::format("intrude: warning: --diameter {:g} m lies outside the fitted diameters [{:g}, {:g}] m\n", q.diameter_m,
                             r.diameter_min_m, r.diameter_max_m);
  }
  if (outside(q.gravity_m_s2, r.gravity_min_m_s2, r.gravity_max_m_s2)) {
    std::cerr << fmt::format("intrude: warning: --gravity {:g} m/s^2 lies outside the fitted gravities [{:g}, {:g}] m/s^2\n",
                             q.gravity_m_s2, r.gravity_min_m_s2, r.gravity_max_m_s2);
  }
  if (q.max_depth_m > r.max_depth_m * (1 + 1e-9)) {
    std::cerr << fmt::format("intrude: warning: --max-depth {:g} m goes below the deepest fitted curve ({:g} m)\n", q.max_depth_m,
                             r.max_depth_m);
  }
  if (q.shape != IntruderShapeKind::rod) {
    std::cerr << fmt::format("intrude: warning: --shape {}: the model was fitted to the rod; the {} is resistive force theory "
                             "with its scale from alpha, quasi-static (no impact transient)\n",
                             shape_name(q.shape), shape_name(q.shape));
  }
}

}  // namespace

std::string prediction_csv(const PredictOptions& o, bool warn) {
  require_positive("--speed", o.speed_m_s);
  if (o.diameter_m) require_positive("--diameter", *o.diameter_m);
  if (o.gravity_m_s2) require_positive("--gravity", *o.gravity_m_s2);
  if (o.max_depth_m) require_positive("--max-depth", *o.max_depth_m);
  if (!(o.half_angle_deg >= 1.0 && o.half_angle_deg <= 89.0)) {
    throw InputError("--half-angle-deg", fmt::format("{:g}", o.half_angle_deg), "must be in [1, 89] degrees");
  }
  PredictionQuery q;
  q.shape = parse_shape(o.shape);
  const IntrusionModel model = read_model(o.model_path);
  q.speed_m_s = o.speed_m_s;
  // Unset, the diameter and gravity are the fitted ones; where several were fitted, 2 cm and 9.81.
  const ModelRange& range = model.range;
  q.diameter_m = o.diameter_m.value_or(range.diameter_min_m == range.diameter_max_m ? range.diameter_min_m : 0.02);
  q.gravity_m_s2 = o.gravity_m_s2.value_or(range.gravity_min_m_s2 == range.gravity_max_m_s2 ? range.gravity_min_m_s2 : 9.81);
  q.max_depth_m = o.max_depth_m.value_or(model.range.max_depth_m);
  q.half_angle_rad = o.half_angle_deg * kPi / 180.0;
  q.row_depth_m = model.grains.diameter_m / 10.0;
  if (warn) warn_outside_range(model, q);
  std::string csv = o.band ? "depth_m,time_s,force_z_N,force_low_N,force_high_N\n" : "depth_m,time_s,force_z_N\n";
  for (const PredictionRow& r : predict(model, q)) {
    csv += fmt::format("{:.9g},{:.9g},{:.9g}", r.depth_m, r.time_s, r.force_N);
    csv += o.band ? fmt::format(",{:.9g},{:.9g}\n", r.force_low_N, r.force_high_N) : "\n";
  }
  return csv;
}

void predict_curve(const PredictOptions& o) {
  // An unreadable model is left to the reader of its kind to name.
  bool rft = false;
  try {
    rft = read_json(o.model_path).value("kind", "") == "rft";
  } catch (const InputError&) {
  }
  if (rft && !o.scenario_path) throw InputError("--scenario", "(missing)", "an RFT model predicts a scenario's plate and motion: give --scenario");
  if (!rft && o.scenario_path) throw InputError("--scenario", *o.scenario_path, "is for an RFT model (intrude fit --rft); this model takes --speed");
  if (!o.overrides.empty() && !o.scenario_path) throw InputError("--set", o.overrides.front(), "overrides a key of --scenario: give --scenario");
  if (!rft && !(o.speed_m_s > 0.0)) throw InputError("--speed", fmt::format("{:g}", o.speed_m_s), "must be > 0 m/s (required for this model)");
  const std::string csv = rft ? rft_prediction_csv(o.model_path, *o.scenario_path, o.overrides) : prediction_csv(o, true);
  if (o.out_path) {
    write_file_atomically(*o.out_path, csv);
  } else {
    std::cout << csv;
  }
}

}  // namespace intrude
