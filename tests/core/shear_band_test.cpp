// Tier T0 (unit): the onset of the flowing layers above a non-shearable bed (Fig. 20 a).
#include "sim/core/observables/shear_band.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace granular::core::observables {
namespace {

std::vector<Estimate> profile(const std::vector<double>& z, double (*f)(double), double err) {
  std::vector<Estimate> v;
  for (double zk : z) v.push_back({f(zk), err});
  return v;
}

std::vector<double> centres(double lo, double hi, int n) {
  std::vector<double> z;
  for (int k = 0; k < n; ++k) z.push_back(lo + (k + 0.5) * (hi - lo) / n);
  return z;
}

// A bed at rest up to z = 1 under a linear flow to v = 2 at the top wall (z = 5): the 10 %
// threshold (v = 0.2) is crossed at z = 1.4. Linear between layer centres, so exact.
double bed_then_linear(double z) { return z < 1.0 ? 0.0 : 0.5 * (z - 1.0); }

TEST(ShearBand, PiecewiseLinearProfileIsExact) {
  const std::vector<double> z = centres(-5.0, 5.0, 20);  // centres every 0.5, from -4.75
  std::vector<Estimate> v;
  for (double zk : z) v.push_back({bed_then_linear(zk + 5.0), 0.01});
  const auto on = shear_band_onset(z, v, -5.0, 0.0, 2.0, 0.1);
  ASSERT_TRUE(on.has_value());
  EXPECT_NEAR(on->z + 5.0, 1.4, 1e-12);
  EXPECT_EQ(on->layer, 3u);  // centre 1.75 above the wall is the first at or above v = 0.2
}

TEST(ShearBand, FluidFromTheWallInterpolatesFromTheWallItself) {
  // Couette flow with no bed: v = z' / 10 * 2 with z' above the wall; 10 % is at z' = 1.
  const std::vector<double> z = centres(0.0, 10.0, 4);  // 1.25, 3.75, ...
  const auto v = profile(z, [](double zk) { return 0.2 * zk; }, 0.0);
  const auto on = shear_band_onset(z, v, 0.0, 0.0, 2.0, 0.1);
  ASSERT_TRUE(on.has_value());
  EXPECT_EQ(on->layer, 0u);
  EXPECT_NEAR(on->z, 1.0, 1e-12);
  EXPECT_EQ(on->error, 0.0);
}

TEST(ShearBand, ErrorPropagatesTheLayerNoise) {
  // Gaussian noise of s.d. s on each layer mean: the scatter of the crossing over many
  // realisations must match the reported error (within the 5 % sampling error of 400 draws,
  // allowing 4 of them) where the crossing stays between the same two layers.
  const std::vector<double> z = {0.5, 1.5, 2.5, 3.5};
  const double s = 0.01;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, s);
  double sum = 0.0, sum2 = 0.0, err = 0.0;
  constexpr int kDraws = 400;
  for (int r = 0; r < kDraws; ++r) {
    std::vector<Estimate> v = {{0.0 + g(rng), s}, {0.1 + g(rng), s}, {0.5 + g(rng), s}, {0.9 + g(rng), s}};
    const auto on = shear_band_onset(z, v, 0.0, 0.0, 1.0, 0.3);
    ASSERT_TRUE(on.has_value());
    ASSERT_EQ(on->layer, 2u);
    sum += on->z;
    sum2 += on->z * on->z;
    err += on->error;
  }
  const double mean = sum / kDraws;
  const double sd = std::sqrt(sum2 / kDraws - mean * mean);
  EXPECT_NEAR(mean, 2.0, 4.0 * sd / std::sqrt(kDraws));
  EXPECT_NEAR(sd, err / kDraws, 4.0 * 0.035 * sd);  // s.e. of an s.d. from 400 draws: 3.5 %
}

TEST(ShearBand, NeverReachedAndBadInput) {
  const std::vector<double> z = {0.5, 1.5};
  const std::vector<Estimate> v = {{0.0, 0.0}, {0.05, 0.0}};
  EXPECT_FALSE(shear_band_onset(z, v, 0.0, 0.0, 1.0, 0.1).has_value());
  EXPECT_FALSE(shear_band_onset(z, v, 0.0, 0.0, 0.0, 0.1).has_value());  // no shear at all
  EXPECT_THROW((void)shear_band_onset(z, v, 0.0, 0.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW((void)shear_band_onset(z, v, 0.0, 0.0, 1.0, 1.0), std::invalid_argument);
  const std::vector<double> unsorted = {1.5, 0.5};
  EXPECT_THROW((void)shear_band_onset(unsorted, v, 0.0, 0.0, 1.0, 0.1), std::invalid_argument);
  const std::vector<double> short_z = {0.5};
  EXPECT_THROW((void)shear_band_onset(short_z, v, 0.0, 0.0, 1.0, 0.1), std::invalid_argument);
  // A top wall moving in the negative direction: the fraction is of the signed difference.
  const std::vector<Estimate> neg = {{-0.05, 0.0}, {-0.3, 0.0}};
  const auto on = shear_band_onset(z, neg, 0.0, 0.0, -1.0, 0.1);
  ASSERT_TRUE(on.has_value());
  EXPECT_NEAR(on->z, 0.5 + 0.2, 1e-12);
}

}  // namespace
}  // namespace granular::core::observables
