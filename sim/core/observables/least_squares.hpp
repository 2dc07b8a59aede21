#pragma once
/// @file least_squares.hpp
/// Straight-line least-squares fits (thin wrappers over GSL gsl_fit_linear / gsl_fit_wlinear)
/// shared by the observables' exponent and rate fits.
#include <cstddef>
#include <span>

namespace granular::core::observables {

/// y = intercept + slope * x, with standard errors.
struct LinearFit {
  double intercept = 0.0;
  double slope = 0.0;
  double intercept_error = 0.0;
  double slope_error = 0.0;
  double covariance = 0.0;  ///< cov(intercept, slope)
  double chi2 = 0.0;        ///< sum of squared (weighted) residuals
  std::size_t points = 0;
};

/// Ordinary least squares. Parameter errors are estimated from the scatter of the points about
/// the line (residual variance chi2 / (n - 2)), as gsl_fit_linear does; they assume independent
/// residuals and so understate the error of strongly correlated data (e.g. an MSD curve).
/// Throws std::invalid_argument for fewer than 3 points or mismatched sizes.
[[nodiscard]] LinearFit fit_line(std::span<const double> x, std::span<const double> y);

/// Weighted least squares with known standard deviations sigma_y (> 0) of the y values.
/// Parameter errors follow from sigma_y alone (not rescaled by chi2), as gsl_fit_wlinear does;
/// compare chi2 with points - 2 to judge them. Throws for fewer than 3 points.
[[nodiscard]] LinearFit fit_line_weighted(std::span<const double> x, std::span<const double> y,
                                          std::span<const double> sigma_y);

}  // namespace granular::core::observables
