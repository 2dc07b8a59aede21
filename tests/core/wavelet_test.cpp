// Tier: unit (~1 s). The Morlet wavelet transform (sim/core/observables/wavelet.hpp) on the
// paper's test signals (Fig. 19 a): a sine whose period steps from 0.02 s to 0.028 s (the ridge
// follows the period within 2 % away from the edges and the step; the modulus at the ridge is the
// closed form A sqrt(2 pi a) / 2), and Gaussian white noise (a flat wavelet power, the closed
// form s^2 dt sqrt(pi) at every scale, so no ridge). Fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/core/constants.hpp"
#include "sim/core/observables/wavelet.hpp"

namespace granular::core::observables {
namespace {

TEST(Wavelet, RidgeFollowsASineWhosePeriodSteps) {
  const double dt = 2e-4, duration = 2.0, step = 1.0;  // 0.02 s, then 0.028 s
  const auto n = static_cast<std::size_t>(duration / dt);
  std::vector<double> f(n);
  double phase = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double period = dt * static_cast<double>(k) < step ? 0.02 : 0.028;
    f[k] = 1.5 * std::cos(phase);
    phase += 2.0 * kPi * dt / period;  // continuous phase across the step
  }
  CwtOptions o;
  o.period_min = 0.01;
  o.period_max = 0.05;
  o.periods = 161;  // 1 % apart
  const CwtResult r = morlet_cwt(f, dt, 0.0, o);
  ASSERT_EQ(r.time.size(), n);
  int checked = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = r.time[k];
    // Away from the ends (the cone of influence of the longest period here) and from the step
    // (a wavelet of period T spans about 2 T either side).
    if (r.coi[k] < 0.05 || std::abs(t - step) < 0.15) continue;
    const double expect = t < step ? 0.02 : 0.028;
    EXPECT_NEAR(r.ridge_period[k], expect, 0.02 * expect) << "t = " << t;
    ++checked;
  }
  EXPECT_GT(checked, static_cast<int>(n / 2));
  // The modulus in the middle of the first half against the closed form
  // A/2 sqrt(2 pi a) exp(-(a w1 - w0)^2 / 2) at every scale of the grid (the discrete transform
  // of a long sine differs from it only by the negligible negative-frequency part).
  const std::size_t mid = n / 4;
  const double w1 = 2.0 * kPi / 0.02;
  for (std::size_t j = 0; j < r.period.size(); ++j) {
    const double x = r.scale[j] * w1 - o.omega0;
    const double expect = 0.75 * std::sqrt(2.0 * kPi * r.scale[j]) * std::exp(-0.5 * x * x);
    EXPECT_NEAR(r.at(j, mid), expect, 1e-3 * 0.75 * std::sqrt(2.0 * kPi * r.scale[j]))
        << "period " << r.period[j];
  }
}

TEST(Wavelet, WhiteNoiseHasAFlatWaveletPowerAndNoRidge) {
  const double dt = 1e-3, s = 0.7;
  const std::size_t n = 1 << 16;
  std::mt19937_64 rng(19);
  std::normal_distribution<double> g(0.0, s);
  std::vector<double> f(n);
  for (auto& x : f) x = g(rng);
  CwtOptions o;
  o.period_min = 0.005;
  o.period_max = 0.5;
  o.periods = 21;
  const CwtResult r = morlet_cwt(f, dt, 0.0, o);
  const double law = s * s * dt * std::sqrt(kPi);
  double lo = 1e300, hi = 0.0;
  for (std::size_t j = 0; j < r.period.size(); ++j) {
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (r.coi[k] >= r.period[j]) {
        sum += r.at(j, k) * r.at(j, k);
        ++count;
      }
    ASSERT_GT(count, n / 2);
    const double power = sum / static_cast<double>(count);
    // |C|^2 decorrelates over about 2 a: count dt / (2 a) independent values, each with a
    // relative scatter of 1 (exponential); 5 of their standard errors.
    const double independent = static_cast<double>(count) * dt / (2.0 * r.scale[j]);
    EXPECT_NEAR(power / law, 1.0, 5.0 / std::sqrt(independent)) << "period " << r.period[j];
    if (independent >= 500.0) {  // relative scatter <= 4.5 %
      lo = std::min(lo, power);
      hi = std::max(hi, power);
    }
  }
  EXPECT_LT(hi / lo, 1.3);  // no scale stands out beyond about 3 standard errors either way
}

TEST(Wavelet, RefusesBadInput) {
  std::vector<double> f(100, 1.0);
  EXPECT_THROW((void)morlet_cwt(std::vector<double>(4, 0.0), 0.01), std::invalid_argument);
  EXPECT_THROW((void)morlet_cwt(f, 0.0), std::invalid_argument);
  f[7] = NAN;
  EXPECT_THROW((void)morlet_cwt(f, 0.01), std::invalid_argument);
  f[7] = 0.0;
  CwtOptions o;
  o.period_min = 0.001;  // below 2 dt
  EXPECT_THROW((void)morlet_cwt(f, 0.01, 0.0, o), std::invalid_argument);
  o = CwtOptions{};
  o.omega0 = 2.0;
  EXPECT_THROW((void)morlet_cwt(f, 0.01, 0.0, o), std::invalid_argument);
}

}  // namespace
}  // namespace granular::core::observables
