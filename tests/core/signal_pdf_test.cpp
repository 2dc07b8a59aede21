// Tier: unit (< 1 s). The PDF of a time series with its Gaussian and exponential fits
// (sim/core/observables/signal_pdf.hpp): on Gaussian samples the Gaussian fit recovers mu and
// sigma within 4 standard errors and has the smaller KS distance, below 1.6/sqrt(n) (the 0.99
// quantile of the KS distance with estimated parameters, Lilliefors, is ~1.03/sqrt(n)); on
// shifted exponential samples the reverse. The density integrates to 1. Fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/core/observables/signal_pdf.hpp"

namespace granular::core::observables {
namespace {

TEST(SignalPdf, TellsAGaussianFromAnExponential) {
  const std::size_t n = 20000;
  std::mt19937_64 rng(16);
  std::normal_distribution<double> g(15.5, 2.0);
  std::exponential_distribution<double> e(1.0 / 3.0);
  std::vector<double> a(n), b(n);
  for (auto& v : a) v = g(rng);
  for (auto& v : b) v = 4.0 + e(rng);
  const double bound = 1.6 / std::sqrt(static_cast<double>(n));

  const SignalPdf pa = signal_pdf(a);
  EXPECT_NEAR(pa.gaussian.values[0], 15.5, 4.0 * 2.0 / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(pa.gaussian.values[1], 2.0, 4.0 * 2.0 / std::sqrt(2.0 * static_cast<double>(n)));
  EXPECT_LT(pa.gaussian.ks_distance, bound);
  EXPECT_GT(pa.exponential.ks_distance, 10.0 * bound);
  EXPECT_GT(pa.gaussian.log_likelihood, pa.exponential.log_likelihood);
  double integral = 0.0;
  for (std::size_t k = 0; k < pa.density.size(); ++k)
    integral += pa.density[k] * (pa.edges[k + 1] - pa.edges[k]);
  EXPECT_NEAR(integral, 1.0, 1e-12);

  const SignalPdf pb = signal_pdf(b);
  // ML x0 = min is biased up by mean / n; the mean excess within 4 standard errors.
  EXPECT_NEAR(pb.exponential.values[0], 4.0, 20.0 * 3.0 / static_cast<double>(n));
  EXPECT_NEAR(pb.exponential.values[1], 3.0, 4.0 * 3.0 / std::sqrt(static_cast<double>(n)));
  EXPECT_LT(pb.exponential.ks_distance, bound);
  EXPECT_GT(pb.gaussian.ks_distance, 5.0 * bound);
  EXPECT_GT(pb.exponential.log_likelihood, pb.gaussian.log_likelihood);
}

TEST(SignalPdf, RefusesBadInput) {
  EXPECT_THROW((void)signal_pdf({1.0}), std::invalid_argument);
  EXPECT_THROW((void)signal_pdf({1.0, 1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW((void)signal_pdf({1.0, NAN, 2.0}), std::invalid_argument);
  EXPECT_THROW((void)signal_pdf({1.0, 2.0}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace granular::core::observables
