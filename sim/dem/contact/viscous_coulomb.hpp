#pragma once
/// @file viscous_coulomb.hpp
/// Viscous tangential force with a Coulomb cap (no tangential spring, no history).
#include "sim/core/vec.hpp"

namespace granular::dem::contact {

/// Tangential force on particle i (opposing its contact-point slip V_t relative to j):
/// \f[ \mathbf F_t = -\min(\mu F_n^+, \eta |\mathbf V_t|)\, \hat{\mathbf V}_t , \f]
/// i.e. -eta V_t capped by Coulomb's law |F_t| <= mu F_n^+ with F_n^+ = max(F_n, 0) (no friction
/// under a tensile normal force).
/// - Thompson & Grest 1991 (paper Eqs. 13-14): eta = (1/2) gamma_s m.
/// - Generalised nonlinear model (paper Eq. 20): eta = G_t(V_n) = G_n(V_n)/2.
/// Safe at V_t = 0 (returns zero). Units: eta [mass/time], V_t [length/time], F_n [force].
[[nodiscard]] inline core::Vec3 viscous_coulomb_force(const core::Vec3& vt, double eta, double mu,
                                                      double fn) {
  core::Vec3 ft = -eta * vt;
  const double cap = fn > 0.0 ? mu * fn : 0.0;
  const double f2 = ft.squaredNorm();
  if (f2 > cap * cap) ft *= cap / std::sqrt(f2);  // f2 > 0 here, so no division by zero
  return ft;
}

}  // namespace granular::dem::contact
