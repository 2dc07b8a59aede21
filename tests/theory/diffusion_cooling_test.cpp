// Unit tests: self-diffusion (THEORY.md §1.6) and homogeneous cooling (§1.7).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "tests/theory/printed_value.hpp"
#include "theory/cooling.hpp"
#include "theory/diffusion.hpp"
#include "theory/radial_distribution.hpp"
#include "theory/simple_shear.hpp"

namespace granular::theory {
namespace {

using test_support::matches_printed;
const double kSqrtPi = std::sqrt(std::numbers::pi);

TEST(Diffusion, ElasticLimitsCoincideWithChapmanEnskog) {
  // e = 1: steady and HCS forms both reduce to the first-Sonine Chapman-Enskog value (exact).
  for (double phi : {0.01, 0.2, 0.45}) {
    const double chi = g0({G0Model::carnahan_starling}, phi);
    const double ce = self_diffusion_chapman_enskog_reduced(phi, chi);
    EXPECT_NEAR(self_diffusion_steady_reduced(phi, 1.0, chi), ce, 1e-15 * ce);
    EXPECT_NEAR(self_diffusion_hcs_reduced(phi, 1.0, chi), ce, 1e-15 * ce);
    EXPECT_NEAR(ce, 3.0 / (8 * (6 * phi / std::numbers::pi) * chi) / kSqrtPi, 1e-14 * ce);
  }
  EXPECT_DOUBLE_EQ(self_diffusion_chapman_enskog_reduced(0.1, 1.0),
                   self_diffusion_dilute_reduced(0.1));
}

TEST(Diffusion, HcsOverSteadyIsTwoOverOnePlusE) {
  for (double e : {0.3, 0.7, 0.95}) {
    EXPECT_NEAR(
        self_diffusion_hcs_reduced(0.3, e, 2.0) / self_diffusion_steady_reduced(0.3, e, 2.0),
        2.0 / (1.0 + e), 1e-14);
  }
}

TEST(Diffusion, ShearFormsAndTheSeedAnchor) {
  // D* = hat(D) sqrt(T*) (identity), and the seed's anchor: phi = 0.56, e = 0.93, T*_z = 1.62
  // with the seed g_c gives D*_z = 0.032 (THEORY.md §1.6).
  const double chi = g0({G0Model::seed}, 0.56);
  EXPECT_TRUE(matches_printed(self_diffusion_lateral_seed(0.56, 0.93, chi, 1.62), "0.032"));
  EXPECT_NEAR(self_diffusion_shear(0.3, 0.9, 2.5, 1.7),
              self_diffusion_steady_reduced(0.3, 0.9, 2.5) * std::sqrt(1.7), 1e-15);
  // Grad tracer form = seed lateral form when T_yy = T.
  EXPECT_NEAR(self_diffusion_gradient_grad(0.3, 0.9, 2.5, 1.7, 1.7),
              self_diffusion_lateral_seed(0.3, 0.9, 2.5, 1.7), 1e-15);
}

TEST(Diffusion, BadInput) {
  EXPECT_THROW(self_diffusion_shear(0.3, 0.9, 2.0, 0.0), std::invalid_argument);
  EXPECT_THROW(self_diffusion_shear(0.0, 0.9, 2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(self_diffusion_shear(0.3, 1.5, 2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(self_diffusion_hcs_reduced(0.3, 0.0, 2.0), std::invalid_argument);
  EXPECT_THROW(self_diffusion_chapman_enskog_reduced(0.3, -2.0), std::invalid_argument);
}

TEST(Cooling, SonineA2ValuesOfTheoryMd) {
  EXPECT_TRUE(matches_printed(hcs_sonine_a2(0.95), "-0.0097"));
  EXPECT_TRUE(matches_printed(hcs_sonine_a2(0.9), "-0.0146"));
  EXPECT_TRUE(matches_printed(hcs_sonine_a2(0.84), "-0.0150"));
  EXPECT_TRUE(matches_printed(hcs_sonine_a2(0.8), "-0.0126"));
  EXPECT_TRUE(matches_printed(hcs_sonine_a2(0.7), "0.0013"));
  EXPECT_TRUE(matches_printed(hcs_sonine_a2(0.5), "0.0525"));
  EXPECT_NEAR(hcs_sonine_a2(1 / std::numbers::sqrt2), 0.0, 1e-16);
  EXPECT_DOUBLE_EQ(hcs_sonine_a2(1.0), 0.0);
}

TEST(Cooling, MaxwellianRateEqualsLsjcDissipation) {
  // zeta (a2 dropped) = Gamma/((3/2) n m theta) = f5 sqrt(theta)/(1.5 phi sigma) (THEORY.md §1.3).
  const double phi = 0.3, e = 0.8, chi = 2.1, theta = 0.04, sigma = 2e-3;
  const double f5 = lsjc_coefficients(phi, e, chi).f5;
  EXPECT_NEAR(enskog_cooling_rate(phi, e, chi, theta, sigma, false),
              f5 * std::sqrt(theta) / (1.5 * phi * sigma), 1e-12);
  // ... and the collision-unit rate (1 - e^2)/3 = zeta/omega_E.
  EXPECT_NEAR(enskog_cooling_rate(phi, e, chi, theta, sigma, false) /
                  enskog_collision_frequency(phi, chi, theta, sigma),
              (1 - e * e) / 3, 1e-15);
}

TEST(Cooling, HaffLawSolvesTheCoolingEquation) {
  // d theta/dt = -zeta(theta) theta checked by a central difference (h = 1e-6 t0: truncation
  // ~1e-12 relative, rounding ~1e-10) -> tolerance 1e-8 relative.
  const double phi = 0.2, e = 0.9, chi = 1.76, theta0 = 1e-2, sigma = 1e-3;
  const auto start = haff_cooling(phi, e, chi, theta0, sigma, 0.0);
  EXPECT_DOUBLE_EQ(start.temperature, theta0);
  const double t = 3.0 * start.haff_time;
  const double h = 1e-6 * start.haff_time;
  const auto now = haff_cooling(phi, e, chi, theta0, sigma, t);
  const double derivative = (haff_cooling(phi, e, chi, theta0, sigma, t + h).temperature -
                             haff_cooling(phi, e, chi, theta0, sigma, t - h).temperature) /
                            (2 * h);
  const double rhs = -enskog_cooling_rate(phi, e, chi, now.temperature, sigma) * now.temperature;
  EXPECT_NEAR(derivative / rhs, 1.0, 1e-8);
  EXPECT_NEAR(now.temperature, theta0 / 16.0, 1e-17);  // (1 + 3)^-2
}

TEST(Cooling, CollisionUnitsAgreeWithTimeUnits) {
  // Maxwellian: theta(tau(t)) from the per-collision law equals Haff's theta(t) exactly.
  const double phi = 0.1, e = 0.7, chi = 1.3, theta0 = 2.0, sigma = 1.0;
  for (double t : {0.1, 1.0, 10.0}) {
    const auto h = haff_cooling(phi, e, chi, theta0, sigma, t, false);
    EXPECT_NEAR(
        haff_temperature_per_collision(e, theta0, h.collisions_per_particle) / h.temperature, 1.0,
        1e-12);
  }
}

TEST(Cooling, ElasticGasDoesNotCoolAndBadInputThrows) {
  const auto h = haff_cooling(0.2, 1.0, 1.7, 1.0, 1.0, 5.0);
  EXPECT_DOUBLE_EQ(h.temperature, 1.0);
  EXPECT_TRUE(std::isinf(h.haff_time));
  EXPECT_THROW(haff_cooling(0.2, 0.9, 1.7, 1.0, 1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(haff_cooling(0.2, 0.9, 1.7, 0.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(enskog_cooling_rate(0.2, 0.9, 1.7, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(hcs_sonine_a2(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace granular::theory
