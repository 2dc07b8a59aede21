// Unit tests: g0 closures (THEORY.md §1.1).
#include "theory/radial_distribution.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "tests/theory/printed_value.hpp"

namespace granular::theory {
namespace {

using test_support::matches_printed;

const G0Model kAll[] = {G0Model::carnahan_starling, G0Model::lun_savage,         G0Model::torquato,
                        G0Model::ma_ahmadi,         G0Model::chialvo_sundaresan, G0Model::seed};

TEST(RadialDistribution, AllClosuresAreOneAtZeroDensity) {
  for (G0Model m : kAll) EXPECT_DOUBLE_EQ(g0({m}, 0.0), 1.0) << g0_model_name(m);
}

TEST(RadialDistribution, ExactLowDensitySlopeIsFiveHalves) {
  // g0 = 1 + (5/2) phi + O(phi^2) (second virial coefficient). At phi = 1e-6 the O(phi) remainder
  // of (g0 - 1)/phi is ~5e-6; tolerance 2e-5. The seed g_c is excluded: it is not analytic at 0.
  for (G0Model m : kAll) {
    if (m == G0Model::seed) continue;
    const double phi = 1e-6;
    EXPECT_NEAR((g0({m}, phi) - 1.0) / phi, 2.5, 2e-5) << g0_model_name(m);
  }
  // Seed g_c: g_c - 1 ~ (phi/phi_m)^(4 phi_m/3): the ratio to that power law -> 1 (remainder
  // O((phi/phi_m)^0.87) ~ 1e-5 at phi = 1e-6; tolerance 1e-4).
  const double phi = 1e-6;
  EXPECT_NEAR((g0({G0Model::seed}, phi) - 1.0) / std::pow(phi / 0.65, 4.0 * 0.65 / 3.0), 1.0, 1e-4);
}

TEST(RadialDistribution, MaAhmadiQuadraticCoefficientIsB4Over4) {
  // (g0 - 1 - 2.5 phi)/phi^2 -> 4.5904 (the denominator only enters at phi^3); remainder
  // 4.5 phi = 4.5e-4 at phi = 1e-4 -> tolerance 1e-3. MFIX's 4.5094 would fail this.
  const double phi = 1e-4;
  EXPECT_NEAR((g0({G0Model::ma_ahmadi}, phi) - 1.0 - 2.5 * phi) / (phi * phi), 4.5904, 1e-3);
}

TEST(RadialDistribution, ValuesQuotedInTheoryMd) {
  const RadialDistribution seed{G0Model::seed};
  const RadialDistribution cs{G0Model::carnahan_starling};
  EXPECT_TRUE(matches_printed(g0(seed, 0.2), "1.563"));
  EXPECT_TRUE(matches_printed(g0(seed, 0.4), "2.912"));
  EXPECT_TRUE(matches_printed(g0(seed, 0.56), "8.25"));
  EXPECT_TRUE(matches_printed(g0(seed, 0.58), "10.6"));
  EXPECT_TRUE(matches_printed(g0(cs, 0.2), "1.758"));
  EXPECT_TRUE(matches_printed(g0(cs, 0.4), "3.704"));
  EXPECT_TRUE(matches_printed(g0(cs, 0.56), "8.45"));
  EXPECT_TRUE(matches_printed(g0(cs, 0.58), "9.58"));
}

TEST(RadialDistribution, CarnahanStarlingEquationOfState) {
  // Z = 1 + 4 phi g0 = (1 + phi + phi^2 - phi^3)/(1 - phi)^3 (THEORY.md S1): an algebraic identity,
  // rounding-level tolerance. phi = 0.3 gives Z = 3.9738 as printed.
  const double phi = 0.3;
  const double z = 1.0 + 4.0 * phi * g0({G0Model::carnahan_starling}, phi);
  EXPECT_NEAR(z, (1 + phi + phi * phi - phi * phi * phi) / std::pow(1 - phi, 3), 1e-13);
  EXPECT_TRUE(matches_printed(z, "3.9738"));
}

TEST(RadialDistribution, TorquatoIsContinuousAtFreezingAndDivergesAtRcp) {
  const RadialDistribution t{G0Model::torquato};
  const RadialDistribution cs{G0Model::carnahan_starling};
  EXPECT_DOUBLE_EQ(g0(t, 0.49), g0(cs, 0.49));
  EXPECT_NEAR(g0(t, 0.49 + 1e-9), g0(cs, 0.49), 1e-6);  // continuity: slope ~ 30, step 1e-9
  EXPECT_GT(g0(t, 0.6399), 1e3);
  EXPECT_DOUBLE_EQ(g0(t, 0.3), g0(cs, 0.3));
}

TEST(RadialDistribution, DerivativeMatchesCentralDifference) {
  // Central difference, h = 1e-5: truncation h^2 g'''/6 <~ 1e-7 relative for these smooth closures
  // away from their poles, rounding 1e-16/h ~ 1e-11. Tolerance 1e-6 relative.
  for (G0Model m : kAll) {
    for (double phi : {0.05, 0.2, 0.35, 0.48, 0.52, 0.58}) {
      const RadialDistribution c{m};
      const double h = 1e-5;
      const double fd = (g0(c, phi + h) - g0(c, phi - h)) / (2 * h);
      EXPECT_NEAR(g0_derivative(c, phi), fd, 1e-6 * std::abs(fd))
          << g0_model_name(m) << " phi = " << phi;
    }
  }
}

TEST(RadialDistribution, PackingParameterIsConfigurable) {
  const RadialDistribution ls{G0Model::lun_savage, 0.62};
  EXPECT_NEAR(g0(ls, 0.3), std::pow(1.0 - 0.3 / 0.62, -2.5 * 0.62), 1e-14);
  EXPECT_DOUBLE_EQ(g0_phi_limit(ls), 0.62);
  EXPECT_THROW(g0(ls, 0.62), std::invalid_argument);
  EXPECT_DOUBLE_EQ(g0_phi_limit({G0Model::seed}), 0.65);
  EXPECT_DOUBLE_EQ(g0_phi_limit({G0Model::carnahan_starling}), 0.6);
}

TEST(RadialDistribution, OutOfRangeIsAnError) {
  for (G0Model m : kAll) {
    const RadialDistribution c{m};
    EXPECT_THROW(g0(c, -0.01), std::invalid_argument) << g0_model_name(m);
    EXPECT_THROW(g0(c, g0_phi_limit(c)), std::invalid_argument) << g0_model_name(m);
    EXPECT_THROW(g0(c, 0.99), std::invalid_argument) << g0_model_name(m);
    EXPECT_THROW(g0(c, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  }
  EXPECT_THROW(g0({G0Model::carnahan_starling, 0.64}, 0.3), std::invalid_argument);
  EXPECT_THROW(g0({G0Model::torquato, 0.45}, 0.3), std::invalid_argument);
  EXPECT_THROW(g0({G0Model::lun_savage, 1.2}, 0.3), std::invalid_argument);
  EXPECT_THROW(g0_derivative({G0Model::seed}, 0.0), std::invalid_argument);
  try {
    g0({G0Model::seed}, 0.7);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("seed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.65"), std::string::npos) << e.what();
  }
}

TEST(RadialDistribution, NamesRoundTripAndUnknownNamesFail) {
  for (G0Model m : kAll) EXPECT_EQ(parse_g0_model(g0_model_name(m)), m);
  EXPECT_EQ(parse_g0_model("CS"), G0Model::carnahan_starling);
  EXPECT_EQ(parse_g0_model("Ma_Ahmadi"), G0Model::ma_ahmadi);
  EXPECT_EQ(parse_g0_model("gc"), G0Model::seed);
  EXPECT_THROW(parse_g0_model("percus-yevick"), std::invalid_argument);
  EXPECT_THROW(parse_g0_model(""), std::invalid_argument);
}

}  // namespace
}  // namespace granular::theory
