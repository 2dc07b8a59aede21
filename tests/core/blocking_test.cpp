// Tier T0 (unit): the blocking analysis of the standard error (Flyvbjerg & Petersen 1989, level
// chosen by Jonsson's test) against series whose variance of the mean is known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sim/core/observables/block_averager.hpp"

namespace granular::core::observables {
namespace {

/// Stationary AR(1) of unit variance: x_{n+1} = rho x_n + sqrt(1 - rho^2) xi.
std::vector<double> ar1(std::size_t n, double rho, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  std::vector<double> x(n);
  double v = g(rng);
  for (std::size_t k = 0; k < n; ++k) {
    x[k] = v;
    v = rho * v + std::sqrt(1.0 - rho * rho) * g(rng);
  }
  return x;
}

/// Exact variance of the mean of n consecutive values of that AR(1):
/// (1/n) [1 + 2 sum_{k<n} (1 - k/n) rho^k] = (1/n) [(1+rho)/(1-rho) - 2 rho (1 - rho^n)/(n (1-rho)^2)].
double ar1_variance_of_mean(std::size_t n, double rho) {
  const double nd = static_cast<double>(n);
  return ((1.0 + rho) / (1.0 - rho) - 2.0 * rho * (1.0 - std::pow(rho, nd)) /
                                          (nd * (1.0 - rho) * (1.0 - rho))) / nd;
}

TEST(Blocking, LevelsHalveTheSeriesAndLevelZeroIsTheNaiveError) {
  const std::vector<double> x = {1, 4, 2, 8, 5, 7, 3, 6, 9, 0};
  const Blocking b = blocking(x);
  ASSERT_EQ(b.levels.size(), 3u);  // 10, 5, 2 block means (an odd last value is dropped)
  EXPECT_EQ(b.levels[0].blocks, 10u);
  EXPECT_EQ(b.levels[1].blocks, 5u);
  EXPECT_EQ(b.levels[2].blocks, 2u);
  EXPECT_EQ(b.levels[2].block_length, 4u);
  EXPECT_DOUBLE_EQ(b.mean, 4.5);
  double s2 = 0.0;
  for (double v : x) s2 += (v - 4.5) * (v - 4.5);
  EXPECT_NEAR(b.levels[0].error, std::sqrt(s2 / 9.0 / 10.0), 1e-12);
  EXPECT_NEAR(b.variance, s2 / 9.0, 1e-12);
  // Level 2 holds the means of (1,4,2,8) and (5,7,3,6): 3.75 and 5.25 -> error 0.75.
  EXPECT_NEAR(b.levels[2].error, 0.75, 1e-12);
  // The test statistics accumulate from the deepest level up.
  EXPECT_GE(b.levels[0].statistic, b.levels[1].statistic);
  EXPECT_TRUE(std::isnan(blocking(std::vector<double>{1.0}).error));
  // A constant series: exact mean, zero error, converged at any length.
  const Blocking c = blocking(std::vector<double>(5, 2.5));
  EXPECT_EQ(c.error, 0.0);
  EXPECT_TRUE(c.converged);
  EXPECT_FALSE(blocking(x).converged);  // 10 values: fewer than kPlateauBlocks blocks
}

TEST(Blocking, CorrelatedReplicasMatchTheExactVarianceOfTheMean) {
  // 400 replicas of n = 2^14 values with rho = 0.9 (integrated correlation time
  // (1+rho)/(1-rho) = 19 values). The mean of the 400 error^2 estimates has a statistical
  // s.d. of about sqrt(2/M)/sqrt(400) < 1 % for M >= 64 blocks at the chosen level, plus the
  // scatter of the correction factor (1 + 2 rho_j), s.d. ~ 2/sqrt(M)/sqrt(400) < 1.3 %; the
  // remaining bias is O(rho^L) and that of rho_j's estimate, -1/M: hence the band 0.92 ... 1.08.
  // (Without the correction the mean ratio is 0.82: the test alone picks blocks of 64 values,
  // whose adjacent means still correlate by 0.07.)
  std::mt19937_64 rng(20261220);
  const std::size_t n = 1 << 14;
  const double rho = 0.9;
  const double exact = ar1_variance_of_mean(n, rho);
  constexpr int kReplicas = 400;
  double sum_ratio = 0.0;
  int covered = 0;
  int converged = 0;
  double sum_neff = 0.0;
  for (int r = 0; r < kReplicas; ++r) {
    const Estimate e = blocking_estimate(ar1(n, rho, rng));
    sum_ratio += e.error * e.error / exact;
    if (std::abs(e.mean) < e.error) ++covered;
    if (e.converged) ++converged;
    sum_neff += e.effective_samples;
  }
  EXPECT_GT(sum_ratio / kReplicas, 0.92);
  EXPECT_LT(sum_ratio / kReplicas, 1.08);
  // One-sigma coverage 68.3 %; binomial s.d. over 400 replicas 2.3 %: 3 of them, plus the bias.
  EXPECT_GT(covered, static_cast<int>(0.60 * kReplicas));
  EXPECT_LT(covered, static_cast<int>(0.76 * kReplicas));
  EXPECT_GE(converged, static_cast<int>(0.95 * kReplicas));
  // Independent samples: n (1 - rho)/(1 + rho) = 862 (the unit variance over the exact
  // variance of the mean, 1/(n Var) = 1/19 of n).
  EXPECT_NEAR(sum_neff / kReplicas, 1.0 / exact, 0.15 / exact);
  // The error of the fixed 20-block estimator is the same here (blocks of 819 values >> 19);
  // the difference shows in short series (next test).
}

TEST(Blocking, ShortSeriesOfALongCorrelationAreFlagged) {
  // n = 256 values with a correlation time of 199 values: no level holds kPlateauBlocks
  // independent blocks, so the analysis must say so (5 % of such series slip through, see
  // kPlateauBlocks); independent values of the same length converge.
  std::mt19937_64 rng(7);
  constexpr int kReplicas = 200;
  int flagged = 0;
  int independent_converged = 0;
  for (int r = 0; r < kReplicas; ++r) {
    if (!blocking_estimate(ar1(256, 0.99, rng)).converged) ++flagged;
    if (blocking_estimate(ar1(256, 0.0, rng)).converged) ++independent_converged;
  }
  EXPECT_GE(flagged, static_cast<int>(0.9 * kReplicas));
  EXPECT_GE(independent_converged, static_cast<int>(0.9 * kReplicas));
}

TEST(Blocking, StreamingAveragerAgreesWithTheStoredSeries) {
  // The streaming averager keeps 128-255 blocks of 2^k samples and runs the same analysis on
  // them: its error and effective sample count follow the exact values as the stored-series
  // analysis does. One replica of 2^17 values: the chosen level has >= 32 blocks, so each
  // error has a relative s.d. <= 13 % (and the correction factor as much again): allow 40 %.
  std::mt19937_64 rng(11);
  const std::size_t n = 1 << 17;
  const double rho = 0.9;
  const std::vector<double> x = ar1(n, rho, rng);
  BlockAverager b(1);
  for (double v : x) b.add(v);
  const Estimate streamed = b.estimate();
  const Estimate stored = blocking_estimate(x);
  const double exact = std::sqrt(ar1_variance_of_mean(n, rho));
  EXPECT_NEAR(streamed.error, exact, 0.4 * exact);
  EXPECT_NEAR(stored.error, exact, 0.4 * exact);
  EXPECT_TRUE(streamed.converged);
  const double neff = (1.0 - rho) / (1.0 + rho) * static_cast<double>(n);
  EXPECT_NEAR(streamed.effective_samples, neff, 0.8 * neff);  // (1 +- 0.4)^-2
  EXPECT_DOUBLE_EQ(streamed.mean, stored.mean);
}

TEST(Blocking, WeightedIndependentSamplesCountOnce) {
  // Ratio estimate of independent values with random weights: the effective sample count is
  // the sample count, and the error is the linearised ratio error
  // sqrt(sum w^2 (x - R)^2) / sum w. Relative s.d. of the error with >= 128 blocks: <= 7 %.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(2.0, 1.0);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  BlockAverager b(1);
  std::vector<double> xs, ws;
  constexpr int kN = 1 << 15;
  for (int k = 0; k < kN; ++k) {
    xs.push_back(g(rng));
    ws.push_back(u(rng));
    b.add(xs.back(), ws.back());
  }
  const Estimate e = b.estimate();
  double sw = 0.0, swx = 0.0;
  for (int k = 0; k < kN; ++k) {
    sw += ws[k];
    swx += ws[k] * xs[k];
  }
  const double r = swx / sw;
  double s2 = 0.0;
  for (int k = 0; k < kN; ++k) s2 += ws[k] * ws[k] * (xs[k] - r) * (xs[k] - r);
  const double exact = std::sqrt(s2) / sw;
  EXPECT_NEAR(e.mean, r, 1e-12);
  EXPECT_NEAR(e.error, exact, 0.25 * exact);
  EXPECT_NEAR(e.effective_samples, kN, 0.5 * kN);
  EXPECT_TRUE(e.converged);
}

}  // namespace
}  // namespace granular::core::observables
