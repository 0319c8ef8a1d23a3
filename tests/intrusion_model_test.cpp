// The intrusion model of intrude fit / predict: resistive force theory against closed forms,
// the rod model against the law it states, the fit against curves built from known constants,
// and a model read back from its JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "analysis/intrusion_model.hpp"
#include "analysis/model_fit.hpp"
#include "app/model_json.hpp"
#include "app/predict_command.hpp"

namespace intrude {
namespace {

constexpr double kPi = 3.14159265358979323846;

IntrusionModel known_model() {
  IntrusionModel m;
  m.constants.alpha = {35.0, 2.0};
  m.constants.crossover_t_tilde = {1.0, 0.1};
  m.constants.collapse_exponent = {1.0, 0.1};
  m.constants.peak_prefactor = {9.0, 1.0};
  m.constants.peak_exponent = {2.0, 0.1};
  m.constants.peak_depth_m = {0.001, 0.0002};
  m.constants.decay_length_m = {0.002, 0.0005};
  m.range = {0.5, 2.0, 0.02, 0.02, 9.81, 9.81, 0.08};
  return m;
}

TEST(Rft, GenericCoefficientsGiveOneForAPlateAndAreEvenInTilt) {
  // Li, Zhang & Goldman's nine coefficients are normalised so that the horizontal plate
  // pushed straight down has alpha_z = 1; alpha_z(beta, pi/2) = 0.564 + 0.436 cos 2 beta.
  EXPECT_NEAR(rft_generic_alpha_z(0.0), 1.0, 1e-12);
  for (double beta : {0.1, 0.5, 1.0, 1.5}) {
    EXPECT_NEAR(rft_generic_alpha_z(beta), rft_generic_alpha_z(-beta), 1e-12);
    EXPECT_NEAR(rft_generic_alpha_z(beta), 0.564 + 0.436 * std::cos(2.0 * beta), 1e-12);
  }
}

TEST(Rft, RodFaceWithZetaFromAlphaIsThePapersLaw) {
  const ModelGrains g;
  const double zeta = rft_scale_from_alpha(35.0, g, 9.81);
  for (double z : {0.005, 0.03}) {
    EXPECT_NEAR(rft_force(IntruderShapeKind::rod, zeta, 0.02, 0.0, z), 35.0 * 0.3 * 3000.0 * 9.81 * 0.02 * 0.02 * z, 1e-9);
  }
}

TEST(Rft, SphereMatchesTheClosedFormIntegral) {
  // With u = cos(theta): F = 2 pi R^2 zeta int_{u0}^1 (0.128 + 0.872 u^2)(z - R + R u) du,
  // u0 = max(0, 1 - z / R).
  const double zeta = 1e5, r = 0.01;
  for (double z : {0.002, 0.007, 0.01, 0.02}) {
    const double u0 = std::max(0.0, 1.0 - z / r), c = z - r;
    auto antiderivative = [&](double u) {
      return 0.128 * (c * u + r * u * u / 2.0) + 0.872 * (c * u * u * u / 3.0 + r * u * u * u * u / 4.0);
    };
    const double expected = 2.0 * kPi * r * r * zeta * (antiderivative(1.0) - antiderivative(u0));
    EXPECT_NEAR(rft_force(IntruderShapeKind::sphere, zeta, 2.0 * r, 0.0, z), expected, 2e-5 * expected) << z;
  }
}

TEST(Rft, ConeMatchesAQuadratureOverItsSide) {
  const double zeta = 1e5, theta = 30.0 * kPi / 180.0, z = 0.02;
  // Rings of the side at height s above the tip: area 2 pi s tan(theta) ds / cos(theta).
  double sum = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double s = (i + 0.5) * z / n;
    sum += zeta * rft_generic_alpha_z(kPi / 2.0 - theta) * (z - s) * 2.0 * kPi * s * std::tan(theta) / std::cos(theta) * z / n;
  }
  EXPECT_NEAR(rft_force(IntruderShapeKind::cone, zeta, 0.0, theta, z), sum, 1e-6 * sum);
}

TEST(IntrusionModel, RodReproducesTheLawItWasGiven) {
  const IntrusionModel m = known_model();
  PredictionQuery q;
  q.speed_m_s = 0.5;
  const double fz_scale = 35.0 * 0.3 * 3000.0 * 9.81 * 0.02 * 0.02;
  const double z1 = 0.5 * std::sqrt(0.02 / 9.81);  // t~ = 1
  for (double z : {0.02, 0.03, 0.06}) {
    // Far below the transient: F / F_z = (t~_c / t~)^m before t~_c, 1 after (m = 1: a plateau).
    const double expected = fz_scale * std::max(z, z1);
    EXPECT_NEAR(predicted_force(m, q, z), expected, 1e-3 * expected) << z;
  }
  // The peak: F_z(z_p) + a rho_g D^2 v0^n at z_p.
  EXPECT_NEAR(predicted_force(m, q, 0.001), fz_scale * 0.001 + 9.0 * 3000.0 * 0.02 * 0.02 * 0.25, 1e-9);
  EXPECT_EQ(predicted_force(m, q, 0.0), 0.0);
}

namespace {

// A study whose curves are the model's own, with 2 % noise on the peaks and on F/F_z.
ModelFitStudy study_built_from(const IntrusionModel& truth) {
  ModelFitStudy st;
  st.alpha = truth.constants.alpha;
  st.peak_fit_min_speed_m_s = 0.4;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.02);
  const double exclusion_m = 0.004;
  for (double v0 : {0.5, 1.0, 1.5, 2.0}) {
    PredictionQuery q;
    q.speed_m_s = v0;
    const double zp = truth.constants.peak_depth_m.value;
    const double fz_scale = 35.0 * 0.3 * 3000.0 * 9.81 * 0.02 * 0.02;
    const double peak = predicted_force(truth, q, zp);
    st.speeds.push_back({v0, {peak * (1.0 + noise(rng)), 0.02 * peak}, zp, fz_scale * zp, Estimate{1.0, 0.1}});
    ModelFitCurve c;
    c.v0_m_s = v0;
    for (double z = 1e-4; z < 0.08; z += 1e-4) {
      const double f = predicted_force(truth, q, z);
      c.depth_m.push_back(z);
      c.t_tilde.push_back(z / (v0 * std::sqrt(0.02 / 9.81)));
      c.force_smoothed_N.push_back(f);
      c.f_over_fz.push_back(z < zp + exclusion_m ? NAN : f / (fz_scale * z) + noise(rng));
    }
    st.curves.push_back(c);
  }
  return st;
}

}  // namespace

TEST(IntrusionModel, FitRecoversTheConstantsOfCurvesBuiltFromThem) {
  const IntrusionModel truth = known_model();
  const ModelFitStudy studies[] = {study_built_from(truth)};
  const IntrusionModel fit = fit_intrusion_model(studies);
  const ModelConstants& c = fit.constants;
  EXPECT_NEAR(c.alpha.value, 35.0, 1e-9);
  EXPECT_NEAR(c.crossover_t_tilde.value, 1.0, 1e-9);
  EXPECT_NEAR(c.collapse_exponent.value, 1.0, 0.05);
  EXPECT_NEAR(c.peak_exponent.value, 2.0, 0.05);
  EXPECT_NEAR(c.peak_prefactor.value, 9.0, 0.5);
  EXPECT_FALSE(c.peak_exponent_assumed);
  EXPECT_NEAR(c.peak_depth_m.value, 0.001, 1e-12);
  EXPECT_NEAR(c.decay_length_m.value, 0.002, 0.0002);
  EXPECT_EQ(fit.range.speed_min_m_s, 0.5);
  EXPECT_EQ(fit.range.speed_max_m_s, 2.0);
}

// roth2021's fast peaks come above the mean surface (-0.1 to -0.4 mm): the fitted model must
// still be one that predicts, with its peak a twentieth of a grain below the surface.
TEST(IntrusionModel, PeaksAboveTheSurfaceGiveAModelThatPredicts) {
  ModelFitStudy st = study_built_from(known_model());
  for (ModelFitSpeed& sp : st.speeds) sp.peak_depth_m = -0.0003;
  const ModelFitStudy studies[] = {st};
  const IntrusionModel fit = fit_intrusion_model(studies);
  EXPECT_DOUBLE_EQ(fit.constants.peak_depth_m.value, 0.05 * st.grains.diameter_m);
  PredictionQuery q;
  q.speed_m_s = 2.0;
  for (double z : {1e-5, 1e-4, 1e-3, 1e-2}) {
    const double f = predicted_force(fit, q, z);
    EXPECT_TRUE(std::isfinite(f) && f > 0.0) << "z = " << z << ": " << f;
  }
}

TEST(IntrusionModel, ModelReadBackFromJsonPredictsTheSameBytes) {
  const IntrusionModel m = known_model();
  const auto path = std::filesystem::temp_directory_path() / "intrude_model_roundtrip.json";
  std::ofstream(path) << model_to_json(m, {{"study", "0123456789abcdef", "abc"}}).dump(2);
  const IntrusionModel back = read_model(path);
  for (IntruderShapeKind shape : {IntruderShapeKind::rod, IntruderShapeKind::sphere, IntruderShapeKind::cone}) {
    PredictionQuery q;
    q.speed_m_s = 1.3;
    q.shape = shape;
    const auto a = predict(m, q), b = predict(back, q);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].force_N, b[i].force_N);
      ASSERT_EQ(a[i].force_low_N, b[i].force_low_N);
      ASSERT_EQ(a[i].force_high_N, b[i].force_high_N);
    }
  }
  PredictOptions o;
  o.model_path = path.string();
  o.speed_m_s = 1.3;
  o.band = true;
  EXPECT_EQ(prediction_csv(o, false), prediction_csv(o, false));
}

}  // namespace
}  // namespace intrude
