// Tier T0 (unit): streaming block averager and the stored-series block estimate.
#include "sim/core/observables/block_averager.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace granular::core::observables {
namespace {

TEST(BlockAverager, BlockBookkeepingStaysWithinBounds) {
  BlockAverager b(1, 8);
  for (int k = 1; k <= 1000; ++k) {
    b.add(1.0 * k);
    if (k >= 8) {
      EXPECT_GE(b.complete_blocks(), 8u);
      EXPECT_LE(b.complete_blocks(), 15u);
    }
    // Block size is a power of two and complete blocks never exceed the samples.
    EXPECT_EQ(b.block_size() & (b.block_size() - 1), 0u);
    EXPECT_LE(b.complete_blocks() * b.block_size(), static_cast<std::size_t>(k));
  }
  EXPECT_EQ(b.samples(), 1000u);
  EXPECT_DOUBLE_EQ(b.estimate().mean, 500.5);  // exact mean of 1..1000 (all samples)
  // Complete blocks hold samples in order: block means increase.
  const auto v = b.block_values();
  for (std::size_t i = 1; i < v.size(); ++i) EXPECT_GT(v[i], v[i - 1]);
}

TEST(BlockAverager, IndependentSamplesGiveTheNaiveError) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(3.0, 2.0);
  BlockAverager b(1, 20);
  constexpr int kN = 100000;
  for (int k = 0; k < kN; ++k) b.add(g(rng));
  const Estimate e = b.estimate();
  const double se = 2.0 / std::sqrt(kN);
  EXPECT_NEAR(e.mean, 3.0, 4.0 * se);
  // An error estimate from M >= 20 blocks has relative s.d. ~ 1/sqrt(2 (M - 1)) <= 16%: 4 of them.
  EXPECT_NEAR(e.error, se, 0.65 * se);
}

TEST(BlockAverager, CorrelatedSeriesErrorIncludesTheCorrelationTime) {
  // AR(1): x_{n+1} = rho x_n + sqrt(1 - rho^2) xi, unit variance; the variance of the mean of n
  // samples is (1/n) (1 + rho)/(1 - rho) for n >> 1/(1 - rho): 19/n for rho = 0.9.
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g;
  const double rho = 0.9;
  constexpr int kN = 1 << 19;
  BlockAverager b(1, 20);
  double x = g(rng);
  std::vector<double> series;
  series.reserve(kN);
  for (int k = 0; k < kN; ++k) {
    b.add(x);
    series.push_back(x);
    x = rho * x + std::sqrt(1.0 - rho * rho) * g(rng);
  }
  const double se = std::sqrt((1.0 + rho) / (1.0 - rho) / kN);
  const Estimate e = b.estimate();
  // Blocks of >= 2^14 samples are >> the correlation time 19, so the block bias is < 0.2%;
  // the estimate's own relative s.d. is <= 16% (M >= 20): allow 4 of them.
  EXPECT_NEAR(e.error, se, 0.65 * se);
  EXPECT_NEAR(e.mean, 0.0, 4.0 * se);
  const Estimate s = block_estimate(series, 20);
  EXPECT_NEAR(s.error, se, 0.65 * se);
  // The naive error (ignoring correlation) would be sqrt(19) = 4.4 times smaller.
  EXPECT_GT(e.error, 2.0 / std::sqrt(static_cast<double>(kN)));
}

TEST(BlockAverager, WeightedRatioEstimate) {
  // Values with weights: mean = sum(w x) / sum(w); zero weights ignore NaN values.
  BlockAverager b(2, 2);
  const double nan = std::nan("");
  b.add(std::vector<double>{1.0, nan}, std::vector<double>{2.0, 0.0});
  b.add(std::vector<double>{4.0, 5.0}, std::vector<double>{1.0, 3.0});
  b.add(std::vector<double>{2.0, 7.0}, std::vector<double>{1.0, 1.0});
  EXPECT_DOUBLE_EQ(b.estimate(0).mean, (2.0 + 4.0 + 2.0) / 4.0);
  EXPECT_DOUBLE_EQ(b.estimate(1).mean, (15.0 + 7.0) / 4.0);
  EXPECT_DOUBLE_EQ(b.total_weight(0), 4.0);
  BlockAverager none(1, 2);
  none.add(3.0, 0.0);
  EXPECT_TRUE(std::isnan(none.estimate().mean));
}

TEST(BlockAverager, RatioErrorReducesToBlockMeanScatter) {
  // With unit weights the ratio-estimator residuals are the block means minus the mean, so the
  // error is the blocking analysis of the block means, whose level 0 is s.d./sqrt(M).
  BlockAverager b(1, 4);
  const std::vector<double> x = {1, 2, 3, 5, 8, 13, 21, 34};  // 8 samples -> 4 blocks of 2
  for (double v : x) b.add(v);
  ASSERT_EQ(b.complete_blocks(), 4u);
  const std::vector<double> m = {1.5, 4.0, 10.5, 27.5};
  const double mean = 10.875;
  double s2 = 0.0;
  for (double v : m) s2 += (v - mean) * (v - mean);
  EXPECT_NEAR(blocking(m).levels[0].error, std::sqrt(s2 / (4.0 * 3.0)), 1e-12);
  EXPECT_NEAR(b.estimate().error, blocking(m).error, 1e-12);
  const Estimate s = block_estimate(x, 4);
  EXPECT_DOUBLE_EQ(s.mean, mean);
  EXPECT_NEAR(s.error, std::sqrt(s2 / 12.0), 1e-12);
}

TEST(BlockAverager, AddSumsKeepsTimeWithoutEvents) {
  // Rate estimate N dt / n with an interval without events: the elapsed time still counts.
  BlockAverager b(1, 2);
  b.add_sums(10.0, 5.0);
  b.add_sums(10.0, 0.0);
  EXPECT_DOUBLE_EQ(b.estimate().mean, 4.0);
  EXPECT_THROW((void)block_estimate(std::vector<double>{1.0}, 2), std::invalid_argument);
}

}  // namespace
}  // namespace granular::core::observables
