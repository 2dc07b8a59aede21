#pragma once
/// @file signal_pdf.hpp
/// The probability density of a time series (the wall stress P*(t) of Figs. 16-18, a spring
/// force, an experimental signal) with maximum-likelihood fits of the two laws the paper
/// compares: a Gaussian, N(mu, s), and an exponential shifted to the smallest value,
/// p(x) = exp(-(x - x0) / m) / m for x >= x0 (ML: x0 = min x, m = mean - x0). Each fit reports
/// its log-likelihood per sample and the Kolmogorov-Smirnov distance D = max |F_n - F| between
/// the empirical and the fitted distribution functions (a goodness-of-fit measure; with fitted
/// parameters the classical KS p-value does not apply, so none is given: compare the D of the
/// two laws, and D against 1/sqrt(n)).
#include <cstddef>
#include <string>
#include <vector>

namespace granular::core::observables {

struct DistributionFit {
  std::string law;                  ///< "gaussian" | "exponential"
  std::vector<std::string> names;   ///< parameter names: {mu, sigma} | {x0, mean_excess}
  std::vector<double> values;
  double log_likelihood = 0.0;      ///< per sample
  double ks_distance = 0.0;
};

struct SignalPdf {
  std::size_t samples = 0;
  std::vector<double> edges;    ///< bins + 1 edges over [min, max]
  std::vector<double> density;  ///< normalised: sum density * width = 1
  DistributionFit gaussian, exponential;
};

/// Throws std::invalid_argument for fewer than 2 samples, a non-finite sample, a constant
/// signal or bins < 1.
[[nodiscard]] SignalPdf signal_pdf(const std::vector<double>& x, std::size_t bins = 40);

}  // namespace granular::core::observables
