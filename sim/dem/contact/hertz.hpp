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

/// Hertz normal force with a damping that gives one restitution at every impact speed
/// (Tsuji, Tanaka & Ishida 1992; LAMMPS `damping tsuji`, LIGGGHTS `hertz` with
/// coefficientRestitution):
/// \f[ F_n = K_n \delta^{3/2} + g\, \delta^{1/4} \dot\delta ,\qquad
///      g = \alpha(e) \sqrt{m_{eff} K_n} , \f]
/// with alpha(e) from hertz_restitution_damping(). Positive = repulsive, not clipped at zero.
[[nodiscard]] inline double hertz_restitution_force(double delta, double delta_dot, double kn,
                                                    double g) {
  const double q = std::sqrt(std::sqrt(delta));  // delta^(1/4)
  return kn * delta * q * q + g * q * delta_dot;
}

/// The damping prefactor alpha of hertz_restitution_force() for restitution e (0 < e <= 1),
/// \f[ \alpha(e) = \sqrt5\, (-\ln e) / \sqrt{\pi^2 + \ln^2 e} . \f]
/// With delta = L x, t = T s, L = (m_eff V^2/K_n)^(2/5), T = L/V, the collision is
/// x'' = -x^(3/2) - alpha x^(1/4) x' from x = 0, x' = 1: e depends on alpha alone, not on V.
/// This closed form gives its restitution when the contact ends as the overlap returns to 0
/// (the attractive end of the force is kept, as in LAMMPS without limit_damping); it matches
/// an 8th-order integration of that equation to better than 1e-8 (the bound of
/// tests/dem/hertz_restitution_test.cpp).
/// It is the form of LAMMPS's later `coeff_restitution` damping for Hertz.
[[nodiscard]] inline double hertz_restitution_damping(double e) {
  const double l = std::log(e);
  return std::sqrt(5.0) * (-l) / std::sqrt(3.14159265358979323846 * 3.14159265358979323846 + l * l);
}

/// The inverse of hertz_restitution_damping(): e(alpha) = exp(-pi b / sqrt(1 - b^2)),
/// b = alpha/sqrt(5); 0 for alpha >= sqrt(5) (the spheres do not separate).
[[nodiscard]] inline double hertz_restitution_of_damping(double alpha) {
  const double b = alpha / std::sqrt(5.0);
  if (b >= 1.0) return 0.0;
  return std::exp(-3.14159265358979323846 * b / std::sqrt(1.0 - b * b));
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
