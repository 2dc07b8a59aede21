#pragma once
/// @file linear_kelvin.hpp
/// Linear Kelvin (spring-dashpot) normal contact and its closed-form binary-collision solution.
#include <cmath>

#include "sim/core/constants.hpp"

namespace granular::dem::contact {

/// Normal force magnitude of the linear Kelvin model (Haff & Werner 1986; paper Eq. 12):
/// \f[ F_n = k_n \delta + c \dot\delta, \qquad c = \tfrac12 m \gamma_n , \f]
/// positive = repulsive, along the unit vector k from i to j (acts on j, -F_n on i).
/// The force is not clipped at zero: the closed forms below (contact ends when delta = 0)
/// assume the unclipped law, which can be slightly attractive at the end of a contact.
/// @param delta overlap sigma - |r_ij| (> 0 in contact) [length]
/// @param delta_dot overlap rate [length/time], > 0 while approaching
/// @param kn spring constant [mass/time^2]
/// @param c dashpot coefficient (1/2) m gamma_n [mass/time]
/// Valid for delta > 0 (small overlaps, delta << sigma).
[[nodiscard]] constexpr double linear_kelvin_force(double delta, double delta_dot, double kn,
                                                   double c) {
  return kn * delta + c * delta_dot;
}

/// Damped oscillator of one linear Kelvin collision: reduced mass mu_r, mu_r d2delta/dt2 =
/// -k_n delta - c ddelta/dt. Natural frequency omega0^2 = k_n/mu_r, decay beta = c/(2 mu_r).
struct LinearKelvinCollision {
  double contact_time = 0.0;  ///< t_c = pi / sqrt(omega0^2 - beta^2)
  double restitution = 0.0;   ///< e = exp(-beta t_c)
};

/// Closed-form contact time and restitution of the linear Kelvin model (the contact ends when
/// delta returns to zero, half a damped period):
/// \f[ t_c = \pi\,(k_n/\mu_r - c^2/(4\mu_r^2))^{-1/2}, \qquad e = \exp(-c\, t_c/(2\mu_r)). \f]
/// For two equal spheres (mu_r = m/2, c = m gamma_n / 2) this is the paper's
/// t_c = pi (2 k_n/m - gamma_n^2/4)^(-1/2), e = exp(-gamma_n t_c/2) (Thompson & Grest 1991;
/// paper text after Eq. 12). Units: any consistent set.
/// @return contact_time = +inf (kNever) and restitution 0 when overdamped (beta >= omega0).
[[nodiscard]] inline LinearKelvinCollision linear_kelvin_collision(double kn, double c,
                                                                   double reduced_mass) {
  const double omega0_sq = kn / reduced_mass;
  const double beta = c / (2.0 * reduced_mass);
  const double w_sq = omega0_sq - beta * beta;
  if (w_sq <= 0.0) return {core::kNever, 0.0};
  const double tc = core::kPi / std::sqrt(w_sq);
  return {tc, std::exp(-beta * tc)};
}

}  // namespace granular::dem::contact
