// Unit tests: Fickian mixing series (seed Eq. 18, THEORY.md §1.8).
#include "theory/mixing_series.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granular::theory {
namespace {

constexpr auto kPeriodic = MixingGeometry::periodic;
constexpr auto kWalls = MixingGeometry::no_flux_walls;

/// Independent solution by the method of images (converges fast at short times, where the Fourier
/// series converges slowly): the no-flux box [-1/2, 1/2] is the period-2 extension with the
/// mirrored step (1 on (0, 1), 0 on (-1, 0)); the periodic box has period 1 (1 on (0, 1/2)).
double images(MixingGeometry g, double z, double kappa_t) {
  const double s = std::sqrt(4.0 * kappa_t);
  const double period = g == kWalls ? 2.0 : 1.0;
  const double width = period / 2.0;
  double sum = 0.0;
  for (int k = -60; k <= 60; ++k) {
    const double left = k * period;
    sum += 0.5 * (std::erf((z - left) / s) - std::erf((z - left - width) / s));
  }
  return sum;
}

TEST(MixingSeries, InitialStepIsExact) {
  for (auto g : {kPeriodic, kWalls}) {
    EXPECT_EQ(fickian_mixing_fraction(g, 0.3, 0.0, 0.05, 0.034).value, 1.0);
    EXPECT_EQ(fickian_mixing_fraction(g, -0.3, 0.0, 0.05, 0.034).value, 0.0);
    EXPECT_EQ(fickian_mixing_fraction(g, 0.0, 0.0, 0.05, 0.034).value, 0.5);
    EXPECT_EQ(fickian_mixing_fraction(g, 0.0, 0.0, 0.05, 0.034).error_bound, 0.0);
  }
  EXPECT_EQ(fickian_mixing_fraction(kPeriodic, 0.5, 0.0, 0.05, 0.034).value, 0.5);
  EXPECT_EQ(fickian_mixing_fraction(kWalls, 0.5, 0.0, 0.05, 0.034).value, 1.0);
}

TEST(MixingSeries, AgreesWithTheMethodOfImages) {
  // Two independent representations of the same solution; the series carries its own bound
  // (1e-13 requested), the image sum is converged to rounding. Tolerance 1e-12.
  const double d = 0.52, sigma = 0.034;
  for (auto g : {kPeriodic, kWalls}) {
    for (double t : {0.5, 30.0, 39.0, 400.0}) {
      const double kappa_t = d * sigma * sigma * t;
      for (double z : {-0.5, -0.37, -0.1, 0.0, 0.02, 0.25, 0.49}) {
        const auto s = fickian_mixing_fraction(g, z, t, d, sigma, 1e-13);
        EXPECT_NEAR(s.value, images(g, z, kappa_t), 1e-12) << "t* = " << t << " z* = " << z;
        EXPECT_LE(s.error_bound, 1e-13);
      }
    }
  }
}

TEST(MixingSeries, ErrorBoundIsHonest) {
  // A loosely truncated sum lies within its stated bound of a tightly converged one.
  for (auto g : {kPeriodic, kWalls}) {
    for (double t : {0.05, 3.0, 50.0}) {
      for (double z : {-0.31, 0.07, 0.44}) {
        const auto loose = fickian_mixing_fraction(g, z, t, 0.3, 0.05, 1e-3);
        const auto tight = fickian_mixing_fraction(g, z, t, 0.3, 0.05, 1e-15);
        EXPECT_LE(std::abs(loose.value - tight.value), loose.error_bound + 1e-14);
        EXPECT_LE(loose.terms, tight.terms);
        EXPECT_GT(loose.terms, 0);
      }
    }
  }
}

TEST(MixingSeries, SymmetryConservationAndBoundaryConditions) {
  const double d = 0.2, sigma = 0.043, t = 60.0;
  for (auto g : {kPeriodic, kWalls}) {
    EXPECT_NEAR(fickian_mixing_fraction(g, 0.0, t, d, sigma).value, 0.5, 1e-12);
    for (double z : {0.1, 0.3, 0.45}) {
      EXPECT_NEAR(fickian_mixing_fraction(g, z, t, d, sigma).value +
                      fickian_mixing_fraction(g, -z, t, d, sigma).value,
                  1.0, 1e-12);
    }
    // Total light fraction conserved: ∫ Phi* dz* = 1/2 (composite Simpson, 2000 intervals:
    // error ~h^4 f'''' ~ 1e-12 for this smooth profile; tolerance 1e-10).
    const int n = 2000;
    double integral = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double z = -0.5 + static_cast<double>(i) / n;
      const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
      integral += w * fickian_mixing_fraction(g, z, t, d, sigma).value;
    }
    EXPECT_NEAR(integral / (3.0 * n), 0.5, 1e-10);
  }
  // Zero gradient where required: walls at +-1/2 (one-sided), periodic midpoints +-1/4 (central).
  // Differences of step h = 1e-5: truncation O(h) one-sided (slope error ~ h Phi'' ~ 1e-5).
  const double h = 1e-5;
  const double wall_slope = (fickian_mixing_fraction(kWalls, 0.5, t, d, sigma).value -
                             fickian_mixing_fraction(kWalls, 0.5 - h, t, d, sigma).value) /
                            h;
  EXPECT_NEAR(wall_slope, 0.0, 1e-4);
  const double mid_slope = (fickian_mixing_fraction(kPeriodic, 0.25 + h, t, d, sigma).value -
                            fickian_mixing_fraction(kPeriodic, 0.25 - h, t, d, sigma).value) /
                           (2 * h);
  EXPECT_NEAR(mid_slope, 0.0, 1e-6);
}

TEST(MixingSeries, LateTimesAreTheSlowestMode) {
  // When exp(-8a) ~ 1e-9 the n = 3 term is negligible: Phi* - 1/2 = (2/pi) sin(pi z) e^{-a}.
  const double d = 0.05, sigma = 0.034;
  const double rate = mixing_slowest_mode_rate(kWalls, d, sigma);
  EXPECT_NEAR(rate, std::numbers::pi * std::numbers::pi * sigma * sigma * d, 1e-16);
  EXPECT_NEAR(mixing_slowest_mode_rate(kPeriodic, d, sigma), 4 * rate, 1e-16);
  const double t = 3.0 / rate;
  const double z = 0.3;
  const auto s = fickian_mixing_fraction(kWalls, z, t, d, sigma);
  const double mode = 2 / std::numbers::pi * std::sin(std::numbers::pi * z) * std::exp(-3.0);
  EXPECT_NEAR(s.value - 0.5, mode, 2e-11);  // next term (2/(3 pi)) e^{-27} ~ 4e-13
  EXPECT_LE(s.terms, 3);                    // a = 3: the tail bound after n = 3 is ~4e-34
}

TEST(MixingSeries, BadInputAndUnreachableTolerance) {
  EXPECT_THROW(fickian_mixing_fraction(kWalls, 0.6, 1.0, 0.1, 0.03), std::invalid_argument);
  EXPECT_THROW(fickian_mixing_fraction(kWalls, 0.1, -1.0, 0.1, 0.03), std::invalid_argument);
  EXPECT_THROW(fickian_mixing_fraction(kWalls, 0.1, 1.0, 0.0, 0.03), std::invalid_argument);
  EXPECT_THROW(fickian_mixing_fraction(kWalls, 0.1, 1.0, 0.1, 1.5), std::invalid_argument);
  EXPECT_THROW(fickian_mixing_fraction(kWalls, 0.1, 1.0, 0.1, 0.03, 0.0), std::invalid_argument);
  EXPECT_THROW(fickian_mixing_fraction(kWalls, 0.1, 1e-9, 0.1, 0.03, 1e-12, 100),
               std::runtime_error);
}

}  // namespace
}  // namespace granular::theory
