// Unit tests: LSJC and GD99 simple-shear formulas (THEORY.md §1.2-1.3).
#include "theory/simple_shear.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "tests/theory/printed_value.hpp"

namespace granular::theory {
namespace {

using test_support::matches_printed;
const double kSqrtPi = std::sqrt(std::numbers::pi);
const RadialDistribution kCs{G0Model::carnahan_starling};

TEST(Lsjc, SampleValuesOfTheoryMd) {
  EXPECT_TRUE(matches_printed(lsjc_temperature(0.2, 0.93, kCs), "2.827"));
  EXPECT_TRUE(matches_printed(lsjc_temperature(0.4, 0.93, kCs), "1.414"));
  EXPECT_TRUE(matches_printed(lsjc_temperature(0.2, 0.84, kCs), "1.214"));
}

TEST(Lsjc, TemperatureIsTheRatioF2OverF5AndClosedFormAgrees) {
  // Two independent codings of T* = f2/f5 (coefficients vs the expanded closed form of
  // THEORY.md §1.2): rounding-level agreement.
  for (double phi : {0.05, 0.3, 0.5}) {
    for (double e : {0.5, 0.84, 0.97}) {
      const double chi = g0(kCs, phi);
      const double pi = std::numbers::pi;
      const double closed =
          5 * pi / (1152 * (1 - e * e) * phi * phi * chi) *
          (4 * (1 + 0.8 * (1 + e) * phi * chi) * (1 + 0.4 * (1 + e) * (3 * e - 1) * phi * chi) /
               ((1 + e) * (3 - e) * chi) +
           384 / (25 * pi) * (1 + e) * phi * phi * chi);
      EXPECT_NEAR(lsjc_temperature(phi, e, chi), closed, 1e-13 * closed);
      const auto f = lsjc_coefficients(phi, e, chi);
      const auto s = lsjc_simple_shear(phi, e, chi);
      EXPECT_NEAR(s.pressure, f.f1 * f.f2 / f.f5, 1e-13 * s.pressure);
      EXPECT_NEAR(s.friction, std::sqrt(f.f2 * f.f5) / f.f1, 1e-13);
    }
  }
}

TEST(Lsjc, DiluteElasticViscosityIsChapmanEnskog) {
  // phi -> 0, e = 1, chi = 1: f2 -> 5 sqrt(pi)/96 (first-Sonine eta0). Corrections are O(phi)
  // = 1e-8 -> tolerance 1e-7 relative.
  const auto f = lsjc_coefficients(1e-8, 1.0, 1.0);
  EXPECT_NEAR(f.f2, 5 * kSqrtPi / 96, 1e-7 * f.f2);
  EXPECT_DOUBLE_EQ(f.f5, 0.0);  // no dissipation for elastic spheres
}

TEST(Lsjc, ElasticEnskogViscosityStructure) {
  // e = 1: f2 = (5 sqrt(pi)/96)[1/g0 + 3.2 phi + 12.34 phi^2 g0]; 12.34 is printed to 4 digits,
  // so the tolerance is the 0.005 phi^2 g0 rounding of that coefficient.
  for (double phi : {0.1, 0.3, 0.5}) {
    const double chi = g0(kCs, phi);
    const double f2 = lsjc_coefficients(phi, 1.0, chi).f2 / (5 * kSqrtPi / 96);
    EXPECT_NEAR(f2, 1 / chi + 3.2 * phi + 12.34 * phi * phi * chi, 0.005 * phi * phi * chi);
  }
}

TEST(Lsjc, ElasticLimitDivergesAsOneOverOneMinusE) {
  // T*(1 - e) has a finite limit as e -> 1: the values at 1 - e = 1e-4 and 1e-5 agree to the
  // O(1 - e) variation of the smooth factors (~1e-4 relative); tolerance 5e-4.
  const double phi = 0.3;
  const double a = lsjc_temperature(phi, 1 - 1e-4, kCs) * 1e-4;
  const double b = lsjc_temperature(phi, 1 - 1e-5, kCs) * 1e-5;
  EXPECT_NEAR(a / b, 1.0, 5e-4);
}

TEST(Lsjc, DenseLimit) {
  // chi -> infinity (phi^2 chi terms dominate): T* -> (pi/(5760(1-e)))[32(3e-1)/(3-e) + 384/pi]
  // (THEORY.md §1.2, ≈ 1.17 at e = 0.93). Corrections O(1/(phi chi)) = 2e-8 at chi = 1e8.
  const double e = 0.93;
  const double pi = std::numbers::pi;
  const double limit = pi / (5760 * (1 - e)) * (32 * (3 * e - 1) / (3 - e) + 384 / pi);
  EXPECT_NEAR(lsjc_temperature(0.5, e, 1e8), limit, 1e-7 * limit);
  EXPECT_TRUE(matches_printed(limit, "1.17"));
}

TEST(Gd99, ElasticViscosityEqualsLsjc) {
  // e = 1: c* = zeta* = 0 and GD99's eta* reduces to LSJC's f2/eta0 exactly (THEORY.md §1.3).
  for (double phi : {0.05, 0.25, 0.5}) {
    const double chi = g0(kCs, phi);
    EXPECT_NEAR(gd99_coefficients(phi, 1.0, chi).eta_star * 5 * kSqrtPi / 96,
                lsjc_coefficients(phi, 1.0, chi).f2, 1e-13);
  }
}

TEST(Gd99, DiluteLimitWhereCStarVanishes) {
  // At e = 1/sqrt(2), c* = 0 exactly, and the dilute limit is
  // T* phi^2 -> 5 pi/(48 (1-e)(1+e)^2 (13-e)) (THEORY.md §1.3). O(phi) corrections: phi = 1e-7.
  const double e = 1 / std::numbers::sqrt2;
  EXPECT_NEAR(gd99_coefficients(0.1, e, 1.5).c_star, 0.0, 1e-15);
  const double phi = 1e-7;
  const double expected = 5 * std::numbers::pi / (48 * (1 - e) * (1 + e) * (1 + e) * (13 - e));
  EXPECT_NEAR(gd99_temperature(phi, e, 1.0) * phi * phi, expected, 1e-6 * expected);
}

TEST(Gd99, CoolingRateAndCStar) {
  // c* = 2 a2; values of a2 from THEORY.md §1.7 (e = 0.9 -> -0.0146, 0.5 -> +0.0525).
  EXPECT_TRUE(matches_printed(gd99_coefficients(0.1, 0.9, 1.3).c_star / 2, "-0.0146"));
  EXPECT_TRUE(matches_printed(gd99_coefficients(0.1, 0.5, 1.3).c_star / 2, "0.0525"));
  const auto g = gd99_coefficients(0.2, 0.8, 1.7);
  EXPECT_NEAR(g.zeta_star, 5.0 / 12 * 1.7 * (1 - 0.64) * (1 + 3 * g.c_star / 32), 1e-15);
  EXPECT_NEAR(g.pressure_factor, 1 + 2 * 1.8 * 0.2 * 1.7, 1e-15);
}

TEST(SimpleShear, BadInputIsAnError) {
  EXPECT_THROW(lsjc_temperature(0.3, 1.0, kCs), std::invalid_argument);  // no steady state
  EXPECT_THROW(lsjc_temperature(0.3, 0.0, kCs), std::invalid_argument);
  EXPECT_THROW(lsjc_temperature(0.3, 1.1, kCs), std::invalid_argument);
  EXPECT_THROW(lsjc_temperature(0.0, 0.9, 1.0), std::invalid_argument);
  EXPECT_THROW(lsjc_temperature(1.0, 0.9, 1.0), std::invalid_argument);
  EXPECT_THROW(lsjc_temperature(0.3, 0.9, -1.0), std::invalid_argument);
  EXPECT_THROW(lsjc_temperature(0.61, 0.9, kCs), std::invalid_argument);  // beyond CS range
  EXPECT_THROW(gd99_temperature(0.3, 1.0, 2.0), std::invalid_argument);
  EXPECT_THROW(gd99_temperature(std::nan(""), 0.9, 2.0), std::invalid_argument);
  try {
    lsjc_temperature(0.3, 1.0, 2.0);
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("steady state"), std::string::npos) << ex.what();
  }
}

}  // namespace
}  // namespace granular::theory
