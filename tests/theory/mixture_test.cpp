// Unit tests: binary-mixture (colour) 13-moment coefficients (theory/MIXTURE_NOTE.md).
#include "theory/mixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "theory/diffusion.hpp"
#include "theory/gaussian_closure.hpp"

namespace granular::theory {
namespace {

const double kPi = std::numbers::pi;

TEST(Mixture, SelfAndCrossRelaxationAgainstQuadrature) {
  // The analytic split of the linearised Grad collision moment into the species' own anisotropy
  // (self) and the partner's (cross), MIXTURE_NOTE.md §2, against an independent numerical route:
  // finite differences of the Gaussian collision moments with only one species sheared.
  // I_xy/eps = -(2/5)(1+e) sqrt(pi theta) x {self, cross}; first neglected term O(eps^2) relative
  // (eps = 1e-6) -> tolerance 1e-6 relative.
  const double theta = 0.8;
  const double eps = 1e-6;
  for (double e : {0.5, 0.84, 1.0}) {
    const ShearTensor iso{theta, theta, theta, 0.0};
    ShearTensor sheared = iso;
    sheared.xy = eps;
    const auto r = grad_mixture_relaxation(e);
    const double unit = -0.4 * (1 + e) * std::sqrt(kPi * theta);
    const double self = gaussian_collision_moments(e, sheared, iso, 0.0).source.xy / eps;
    const double cross = gaussian_collision_moments(e, iso, sheared, 0.0).source.xy / eps;
    EXPECT_NEAR(self, unit * r.self, 1e-6 * std::abs(unit * r.self)) << "e = " << e;
    EXPECT_NEAR(cross, unit * r.cross, 1e-6 * std::abs(unit * r.cross)) << "e = " << e;
    EXPECT_NEAR(r.self + r.cross, 2 * (3 - e), 1e-14);  // one-component nu_eta recovered
  }
}

TEST(Mixture, GradientDeviatorIsLutskosDiluteResult) {
  // 1 + a_zz/theta = P_yy/(n T) = 2(2+e)/(3(3-e)) (Lutsko 2004, D10 at D = 3).
  for (double e : {0.3, 0.9, 1.0}) {
    EXPECT_NEAR(1 + grad_gradient_deviator(e), 2 * (2 + e) / (3 * (3 - e)), 1e-15);
  }
}

TEST(Mixture, CoefficientsReduceToTheSeedAndToEachOther) {
  const double phi = 0.3, e = 0.84, chi = 2.478, t = 0.74;
  const auto c = binary_mixture_coefficients(phi, e, chi, t);
  EXPECT_NEAR(c.self_diffusion, self_diffusion_shear(phi, e, chi, t), 1e-15);
  EXPECT_NEAR(c.mobility * t, c.self_diffusion, 1e-15);  // D = T/nu_D, B = 1/nu_D
  EXPECT_NEAR(c.thermal_diffusion / c.self_diffusion, 1 + 2 * (1 + e) * phi * chi, 1e-14);
  EXPECT_NEAR(c.potential, -t * (1 - e) * (5 + 4 * (1 + e) * phi * chi) / (3 * (3 - e)), 1e-15);
  EXPECT_NEAR(c.effective_diffusion, c.self_diffusion + c.mobility * c.potential, 1e-15);
  // Elastic spheres: no normal-stress anisotropy at this order, hence no stress-induced drift.
  EXPECT_DOUBLE_EQ(binary_mixture_coefficients(phi, 1.0, chi, t).potential, 0.0);
}

TEST(Mixture, BadInput) {
  EXPECT_THROW(binary_mixture_coefficients(0.3, 0.9, 2.0, 0.0), std::invalid_argument);
  EXPECT_THROW(binary_mixture_coefficients(0.3, 0.0, 2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(binary_mixture_coefficients(-0.3, 0.9, 2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(grad_mixture_relaxation(1.2), std::invalid_argument);
}

}  // namespace
}  // namespace granular::theory
