#include "sim/core/observables/least_squares.hpp"

#include <gsl/gsl_fit.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace granular::core::observables {

LinearFit fit_line(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) throw std::invalid_argument("fit_line: x and y differ in size");
  if (x.size() < 3) throw std::invalid_argument("fit_line: need at least 3 points");
  LinearFit f;
  double c00 = 0.0;
  double c01 = 0.0;
  double c11 = 0.0;
  gsl_fit_linear(x.data(), 1, y.data(), 1, x.size(), &f.intercept, &f.slope, &c00, &c01, &c11,
                 &f.chi2);
  f.intercept_error = std::sqrt(c00);
  f.slope_error = std::sqrt(c11);
  f.covariance = c01;
  f.points = x.size();
  return f;
}

LinearFit fit_line_weighted(std::span<const double> x, std::span<const double> y,
                            std::span<const double> sigma_y) {
  if (x.size() != y.size() || x.size() != sigma_y.size()) {
    throw std::invalid_argument("fit_line_weighted: x, y and sigma_y differ in size");
  }
  if (x.size() < 3) throw std::invalid_argument("fit_line_weighted: need at least 3 points");
  std::vector<double> w(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(sigma_y[i] > 0.0)) throw std::invalid_argument("fit_line_weighted: sigma_y must be > 0");
    w[i] = 1.0 / (sigma_y[i] * sigma_y[i]);
  }
  LinearFit f;
  double c00 = 0.0;
  double c01 = 0.0;
  double c11 = 0.0;
  gsl_fit_wlinear(x.data(), 1, w.data(), 1, y.data(), 1, x.size(), &f.intercept, &f.slope, &c00,
                  &c01, &c11, &f.chi2);
  f.intercept_error = std::sqrt(c00);
  f.slope_error = std::sqrt(c11);
  f.covariance = c01;
  f.points = x.size();
  return f;
}

}  // namespace granular::core::observables
