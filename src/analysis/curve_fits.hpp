#pragma once
// Fits for noisy force curves. Rows of a force trace are correlated over about a grain
// diameter of travel, so every uncertainty here counts independent samples through the
// residuals' integrated autocorrelation time, not through the number of rows.
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace intrude {

struct Estimate {
  double value = 0.0;
  double uncertainty = 0.0;  // one standard deviation
};

// Centred moving average over 2 * half_window + 1 rows; the window shrinks at the ends.
std::vector<double> moving_average(std::span<const double> y, std::size_t half_window);

// Integrated autocorrelation time 1 + 2 sum rho_k (>= 1), in rows, summed over Sokal's
// automatic window (up to the first lag M >= 5 tau).
double correlation_time(std::span<const double> residuals);

// y = k x by least squares.
Estimate fit_through_origin(std::span<const double> x, std::span<const double> y);

// y = a + b x by least squares, uncertainties as for fit_through_origin.
struct LineFit {
  Estimate intercept, slope;
};
LineFit fit_line(std::span<const double> x, std::span<const double> y);

// Mean and standard error of the mean (nan uncertainty for a single value).
Estimate mean_and_error(std::span<const double> values);

// log y = log A + n log x, weighted by the relative uncertainties of y (equal weights where
// they are missing); with more than two points the covariance is scaled by chi^2/dof when
// that exceeds 1.
struct PowerLawFit {
  double log_prefactor = 0.0, exponent = 0.0;
  double var_log_prefactor = 0.0, var_exponent = 0.0, cov = 0.0;
  double prefactor() const;
};
std::optional<PowerLawFit> fit_power_law(std::span<const double> x, std::span<const double> y,
                                         std::span<const double> y_uncertainty);

// y = 1 + s max(0, t_c - t): a linear decline that meets 1 at t_c and stays there. Returns
// nothing when the best t_c lies at the end of the data (the curve never levels off). The
// uncertainty is the spread of refits to a moving-block bootstrap of the residuals (which
// keeps their correlation). `weights` (optional) are inverse variances up to a common factor.
struct HingeFit {
  Estimate crossover;
  double slope = 0.0;
  double residual_rms = 0.0;
};
std::optional<HingeFit> fit_hinge(std::span<const double> t, std::span<const double> y, std::span<const double> weights = {});

// Inverse-variance weighted mean; the uncertainty is scaled by sqrt(chi^2/dof) when above 1.
Estimate weighted_mean(std::span<const Estimate> values);

}  // namespace intrude
