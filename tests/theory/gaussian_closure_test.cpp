// Unit tests: collision moments and the Gaussian-closure solver (THEORY.md §1.4-1.5, S7).
#include "theory/gaussian_closure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "tests/theory/printed_value.hpp"
#include "theory/simple_shear.hpp"

namespace granular::theory {
namespace {

using test_support::matches_printed;
const double kPi = std::numbers::pi;
const double kSqrtPi = std::sqrt(kPi);

ShearTensor isotropic(double theta) { return {theta, theta, theta, 0.0}; }

TEST(GaussianCollisionMoments, IsotropicMaxwellianLimit) {
  // Maxwellian at theta, no shift: tr I = -4 sqrt(pi)(1-e^2) theta^(3/2) (i.e. C_ii = -3 n m theta
  // zeta with the Maxwellian Enskog zeta) and J = (4 pi/3) theta delta (P^c = 2(1+e) phi chi n m
  // theta). Quadrature of a polynomial-times-smooth integrand: rounding-level tolerance 1e-12.
  for (double e : {0.3, 0.8, 1.0}) {
    const double theta = 1.7;
    const auto m = gaussian_collision_moments(e, isotropic(theta), isotropic(theta), 0.0);
    const double trace = -4 * kSqrtPi * (1 - e * e) * std::pow(theta, 1.5);
    EXPECT_NEAR(m.source.trace(), trace, 1e-12 * (1 + std::abs(trace)));
    EXPECT_NEAR(m.source.xx, m.source.zz, 1e-12);
    EXPECT_NEAR(m.source.xy, 0.0, 1e-12);
    EXPECT_NEAR(m.stress_transfer.yy, 4 * kPi / 3 * theta, 1e-12);
    EXPECT_NEAR(m.stress_transfer.xy, 0.0, 1e-12);
  }
}

TEST(GaussianCollisionMoments, LinearGradCoefficients) {
  // Linear coefficients of THEORY.md §1.4, by finite differences (the first neglected terms are
  // O(eps^2) relative, eps = 1e-6 -> tolerance 1e-6 relative):
  //  d I_xy/d Pi_xy   = -(4/5) sqrt(pi)(1+e)(3-e) sqrt(theta)     (nu_eta = nu0 chi (1+e)(3-e)/4)
  //  d I_xy/d shift   = -(pi/15)(1+e)(3e-1) theta                 (shift term of C_xy)
  //  d J_xy/d shift   = -(8 sqrt(pi)/15) sqrt(theta)              (Enskog collisional viscosity)
  const double theta = 1.3;
  const double eps = 1e-6;
  for (double e : {0.6, 0.9}) {
    ShearTensor sheared = isotropic(theta);
    sheared.xy = eps;
    const auto a = gaussian_collision_moments(e, sheared, sheared, 0.0);
    const double nu = -0.8 * kSqrtPi * (1 + e) * (3 - e) * std::sqrt(theta);
    EXPECT_NEAR(a.source.xy / eps, nu, 1e-6 * std::abs(nu));
    const auto b = gaussian_collision_moments(e, isotropic(theta), isotropic(theta), eps);
    const double shift = -kPi / 15 * (1 + e) * (3 * e - 1) * theta;
    EXPECT_NEAR(b.source.xy / eps, shift, 1e-6 * std::abs(shift));
    const double viscous = -8 * kSqrtPi / 15 * std::sqrt(theta);
    EXPECT_NEAR(b.stress_transfer.xy / eps, viscous, 1e-6 * std::abs(viscous));
  }
}

TEST(GaussianClosure, QuadratureIsConverged) {
  // Default 24 x 48 nodes against 48 x 96 (the resolution used for THEORY.md's table): the
  // integrands are analytic on the sphere, measured agreement < 1e-10; tolerance 1e-9.
  GaussianClosureOptions fine;
  fine.polar_nodes = 48;
  fine.azimuthal_nodes = 96;
  const RadialDistribution cs{G0Model::carnahan_starling};
  for (auto [phi, e] : {std::pair{0.01, 0.5}, std::pair{0.3, 0.84}, std::pair{0.55, 0.93}}) {
    const auto a = gaussian_closure_simple_shear(phi, e, cs);
    const auto b = gaussian_closure_simple_shear(phi, e, cs, fine);
    EXPECT_NEAR(a.t_star / b.t_star, 1.0, 1e-9);
    EXPECT_NEAR(a.temperature.yy / b.temperature.yy, 1.0, 1e-9);
    EXPECT_NEAR(a.stress.xy / b.stress.xy, 1.0, 1e-9);
  }
}

TEST(GaussianClosure, SolutionSatisfiesTheBalances) {
  // Re-evaluate the four steady balances at the returned second moments with an independent call:
  // residual relative to the production terms below 1e-10 (Newton tolerance 1e-12).
  const double phi = 0.25;
  const double e = 0.8;
  const double chi = g0({G0Model::carnahan_starling}, phi);
  const auto r = gaussian_closure_simple_shear(phi, e, chi);
  const double n_sigma2 = 6 * phi / kPi;  // sigma = gamma_dot = 1
  const auto m = gaussian_collision_moments(e, r.temperature, r.temperature, 1.0);
  const double scale = std::abs(r.temperature.yy);
  EXPECT_NEAR(n_sigma2 * chi * m.source.xx, 2 * r.temperature.xy, 1e-10 * scale);
  EXPECT_NEAR(n_sigma2 * chi * m.source.yy, 0.0, 1e-10 * scale);
  EXPECT_NEAR(n_sigma2 * chi * m.source.zz, 0.0, 1e-10 * scale);
  EXPECT_NEAR(n_sigma2 * chi * m.source.xy, r.temperature.yy, 1e-10 * scale);
  EXPECT_NEAR(r.temperature.trace() / 3, r.t_star, 1e-12 * r.t_star);
  // Shear work is positive: -P_xy > 0, mu > 0.
  EXPECT_LT(r.stress.xy, 0.0);
  EXPECT_GT(r.friction, 0.0);
}

TEST(GaussianClosure, DiluteGradValuesOfTheoryMd) {
  // S7: the Gaussian closure in the Boltzmann limit at e = 0.9: P_yy/(n T) = 0.9148 and
  // T* phi^2 = 0.06456 as printed. T* phi^2 carries an Enskog correction linear in phi (measured
  // slope 0.18 with chi = 1): the printed 0.06456 is the value at phi = 1e-4; the phi -> 0 limit
  // is 0.064546 (checked to 4 digits at phi = 1e-6, where the correction is 2e-7).
  const auto at_1e4 = gaussian_closure_simple_shear(1e-4, 0.9, 1.0);
  EXPECT_TRUE(matches_printed(at_1e4.t_star * 1e-8, "0.06456"));
  const auto limit = gaussian_closure_simple_shear(1e-6, 0.9, 1.0);
  EXPECT_TRUE(matches_printed(limit.t_star * 1e-12, "0.06455"));
  EXPECT_TRUE(matches_printed(limit.temperature.yy / limit.t_star, "0.9148"));
}

TEST(GaussianClosure, NearElasticDiluteLimitApproachesLutsko) {
  // As e -> 1 the Gaussian closure tends to Lutsko's dilute Grad closed form
  // T* phi^2 = 5 pi (2+e)/(432 (1-e)(1+e)^2 (3-e)^2) (THEORY.md §1.4: 0.6780 vs 0.6795 at e = 0.99,
  // i.e. 0.2%); the relative difference shrinks ~ (1 - e). Tolerances: 0.3% at 0.99, 0.03% at
  // 0.999.
  for (auto [e, tol] : {std::pair{0.99, 3e-3}, std::pair{0.999, 3e-4}}) {
    const double phi = 1e-6;
    const double lutsko =
        5 * kPi * (2 + e) / (432 * (1 - e) * (1 + e) * (1 + e) * (3 - e) * (3 - e));
    const auto r = gaussian_closure_simple_shear(phi, e, 1.0);
    EXPECT_NEAR(r.t_star * phi * phi / lutsko, 1.0, tol) << "e = " << e;
  }
}

TEST(GaussianClosure, NearElasticDenseLimitApproachesLsjc) {
  // LSJC is the linear-Grad, isotropic-P_yy version of the same moment equations (THEORY.md §1.4);
  // as e -> 1 the anisotropy and the reduced shear rate vanish and the two agree, with a relative
  // difference linear in (1 - e) (measured -0.65 (1 - e) at phi = 0.3, -0.62 (1 - e) at 0.5).
  // Checks: |difference| < (1 - e), and the slope is the same at 1 - e = 1e-3 and 1e-5 to 1%.
  for (double phi : {0.3, 0.5}) {
    const double chi = g0({G0Model::carnahan_starling}, phi);
    double slope[2] = {0.0, 0.0};
    int k = 0;
    for (double e : {0.999, 0.99999}) {
      const auto r = gaussian_closure_simple_shear(phi, e, chi);
      const double difference = r.t_star / lsjc_temperature(phi, e, chi) - 1.0;
      EXPECT_LT(std::abs(difference), 1.0 - e) << "phi = " << phi << " e = " << e;
      slope[k++] = difference / (1.0 - e);
    }
    EXPECT_NEAR(slope[1] / slope[0], 1.0, 1e-2) << "phi = " << phi;
  }
}

TEST(GaussianClosure, BadInputAndNonConvergenceAreErrors) {
  EXPECT_THROW(gaussian_closure_simple_shear(0.3, 1.0, 2.0), std::invalid_argument);
  EXPECT_THROW(gaussian_closure_simple_shear(0.3, -0.1, 2.0), std::invalid_argument);
  EXPECT_THROW(gaussian_closure_simple_shear(1.3, 0.9, 2.0), std::invalid_argument);
  EXPECT_THROW(gaussian_closure_simple_shear(0.3, 0.9, 0.0), std::invalid_argument);
  EXPECT_THROW(gaussian_closure_simple_shear(0.7, 0.9, RadialDistribution{G0Model::seed}),
               std::invalid_argument);
  GaussianClosureOptions odd;
  odd.polar_nodes = 23;
  EXPECT_THROW(gaussian_closure_simple_shear(0.3, 0.9, 2.0, odd), std::invalid_argument);
  GaussianClosureOptions one_iteration;
  one_iteration.max_iterations = 1;
  EXPECT_THROW(gaussian_closure_simple_shear(0.3, 0.7, 2.0, one_iteration), std::runtime_error);
  ShearTensor bad = isotropic(1.0);
  bad.xy = 2.0;  // not positive definite
  EXPECT_THROW(gaussian_collision_moments(0.9, bad, isotropic(1.0), 0.0), std::invalid_argument);
}

TEST(GaussianClosure, ConvergesOverTheWholeParameterPlane) {
  // Robustness sweep: the solver must converge (or throw) — never return a silently wrong value.
  // Every converged result is checked for a positive-definite moment tensor and positive friction.
  const RadialDistribution cs{G0Model::carnahan_starling};
  for (double phi : {0.001, 0.02, 0.1, 0.2, 0.35, 0.5, 0.58}) {
    for (double e : {0.05, 0.3, 0.6, 0.8, 0.95, 0.995}) {
      const auto r = gaussian_closure_simple_shear(phi, e, cs);
      EXPECT_GT(r.temperature.yy, 0.0);
      EXPECT_GT(r.temperature.zz, 0.0);
      EXPECT_GT(r.temperature.xx * r.temperature.yy - r.temperature.xy * r.temperature.xy, 0.0);
      EXPECT_GT(r.friction, 0.0);
      EXPECT_LE(r.residual, 1e-12);
    }
  }
}

}  // namespace
}  // namespace granular::theory
