#pragma once
/// @file hertz.hpp
/// Hertz (nonlinear elastic) normal contact with a per-contact viscous damping, and the
/// closed-form elastic binary collision.
#include <cmath>

namespace granular::dem::contact {

/// Normal force magnitude of the damped Hertz model (paper Eq. 11 and the text after it):
/// \f[ F_n = K_n \delta^{3/2} + G_n \dot\delta , \f]
/// with G_n = G_n(V_n) fixed for the whole contact from the impact normal speed (see
/// impact_damping.hpp). Positive = repulsive. Not clipped at zero (see linear_kelvin_force).
/// @param delta overlap [length] (> 0)
/// @param delta_dot overlap rate [length/time]
/// @param kn K_n [force/length^(3/2)]; sphere on sphere K_n = sigma^(1/2)/(3 gamma_Y),
///        gamma_Y = (1 - nu^2)/E (Hertz 1882; paper after Eq. 11)
/// @param gn damping coefficient [mass/time]
[[nodiscard]] inline double hertz_force(double delta, double delta_dot, double kn, double gn) {
  return kn * delta * std::sqrt(delta) + gn * delta_dot;
}

/// Normal contact stiffness dF_n/d delta of the elastic Hertz law, (3/2) K_n delta^(1/2).
[[nodiscard]] inline double hertz_stiffness(double delta, double kn) {
  return 1.5 * kn * std::sqrt(delta);
}

/// \f[ C_H = \tfrac{2}{5} (5/4)^{2/5} B(2/5, 1/2) = 3.2181\ldots \f], the prefactor of the
/// elastic Hertz contact time T_c = C_H (mu_r/K_n)^(2/5) V^(-1/5).
[[nodiscard]] inline double hertz_time_prefactor() {
  // T_c = 2 (delta_max/V) int_0^1 (1 - x^(5/2))^(-1/2) dx and the integral is (2/5) B(2/5,1/2).
  return 2.0 * std::pow(1.25, 0.4) * 0.4 * std::beta(0.4, 0.5);
}

/// Elastic Hertz binary collision of reduced mass mu_r at normal impact speed V:
/// mu_r d2delta/dt2 = -K_n delta^(3/2) (Hertz 1882; Johnson, Contact Mechanics, 1985, Sec. 11.1).
struct HertzCollision {
  double contact_time = 0.0;  ///< T_c = 3.2181 (mu_r/K_n)^(2/5) V^(-1/5)
  double max_overlap = 0.0;   ///< delta_max = (5 mu_r V^2 / (4 K_n))^(2/5)
  double peak_force = 0.0;    ///< K_n delta_max^(3/2)
};

/// Closed forms of the undamped Hertz collision. Any consistent units; V > 0.
[[nodiscard]] inline HertzCollision hertz_collision(double reduced_mass, double kn, double v) {
  HertzCollision c;
  c.max_overlap = std::pow(1.25 * reduced_mass * v * v / kn, 0.4);
  c.peak_force = kn * c.max_overlap * std::sqrt(c.max_overlap);
  c.contact_time = hertz_time_prefactor() * std::pow(reduced_mass / kn, 0.4) * std::pow(v, -0.2);
  return c;
}

}  // namespace granular::dem::contact
