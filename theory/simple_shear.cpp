#include "theory/simple_shear.hpp"

#include <cmath>
#include <numbers>

#include "theory/detail/checks.hpp"

namespace granular::theory {
namespace {

void check_state(std::string_view function, double phi, double e, double chi, bool steady) {
  detail::require_solid_fraction(function, phi);
  if (steady) {
    detail::require_inelastic_restitution(function, e);
  } else {
    detail::require_restitution(function, e);
  }
  detail::require_contact_value(function, chi);
}

}  // namespace

LsjcCoefficients lsjc_coefficients(double phi, double e, double chi) {
  check_state("lsjc_coefficients", phi, e, chi, false);
  const double pi = std::numbers::pi;
  const double sqrt_pi = std::sqrt(pi);
  const double eta = 0.5 * (1.0 + e);
  const double pc = phi * chi;
  LsjcCoefficients f;
  f.f1 = phi * (1.0 + 4.0 * eta * pc);
  f.f2 = (5.0 * sqrt_pi / 96.0) *
         ((1.0 + 1.6 * eta * pc) * (1.0 + 1.6 * eta * (3.0 * eta - 2.0) * pc) /
              (eta * (2.0 - eta) * chi) +
          768.0 / (25.0 * pi) * eta * phi * pc);
  f.f3 = 8.0 / (3.0 * sqrt_pi) * eta * phi * pc;
  f.f4 = 25.0 * sqrt_pi / (16.0 * eta * (41.0 - 33.0 * eta) * chi) *
         ((1.0 + 2.4 * eta * pc) * (1.0 + 2.4 * eta * eta * (4.0 * eta - 3.0) * pc) +
          64.0 / (25.0 * pi) * (41.0 - 33.0 * eta) * (eta * pc) * (eta * pc));
  f.f5 = 12.0 / sqrt_pi * (1.0 - e * e) * phi * pc;
  return f;
}

SimpleShearState lsjc_simple_shear(double phi, double e, double chi) {
  check_state("lsjc_simple_shear", phi, e, chi, true);
  const LsjcCoefficients f = lsjc_coefficients(phi, e, chi);
  SimpleShearState s;
  s.t_star = f.f2 / f.f5;
  s.pressure = f.f1 * s.t_star;
  s.shear_stress = std::pow(f.f2, 1.5) / std::sqrt(f.f5);
  s.friction = s.shear_stress / s.pressure;
  return s;
}

SimpleShearState lsjc_simple_shear(double phi, double e, const RadialDistribution& closure) {
  return lsjc_simple_shear(phi, e, g0(closure, phi));
}

double lsjc_temperature(double phi, double e, double chi) {
  return lsjc_simple_shear(phi, e, chi).t_star;
}

double lsjc_temperature(double phi, double e, const RadialDistribution& closure) {
  return lsjc_simple_shear(phi, e, closure).t_star;
}

Gd99Coefficients gd99_coefficients(double phi, double e, double chi) {
  constexpr std::string_view kFunction = "gd99_coefficients";
  check_state(kFunction, phi, e, chi, false);
  const double pc = phi * chi;
  Gd99Coefficients g;
  g.c_star = 32.0 * (1.0 - e) * (1.0 - 2.0 * e * e) / (81.0 - 17.0 * e + 30.0 * e * e * (1.0 - e));
  g.zeta_star = 5.0 / 12.0 * chi * (1.0 - e * e) * (1.0 + 3.0 * g.c_star / 32.0);
  g.nu_eta_star = chi * (1.0 + e) * (3.0 - e) / 4.0 * (1.0 - g.c_star / 64.0);
  g.gamma_star = 128.0 / (5.0 * std::numbers::pi) * phi * pc * (1.0 + e) * (1.0 - g.c_star / 32.0);
  g.eta_kinetic_star =
      (1.0 - 0.4 * (1.0 + e) * (1.0 - 3.0 * e) * pc) / (g.nu_eta_star - 0.5 * g.zeta_star);
  g.eta_star = g.eta_kinetic_star * (1.0 + 0.8 * pc * (1.0 + e)) + 0.6 * g.gamma_star;
  g.pressure_factor = 1.0 + 2.0 * (1.0 + e) * pc;
  if (!(g.eta_star > 0.0)) {
    detail::throw_failure(
        kFunction, "first-Sonine shear viscosity eta* = " + detail::format_number(g.eta_star) +
                       " <= 0 at phi = " + detail::format_number(phi) +
                       ", e = " + detail::format_number(e));
  }
  return g;
}

SimpleShearState gd99_simple_shear(double phi, double e, double chi) {
  check_state("gd99_simple_shear", phi, e, chi, true);
  const Gd99Coefficients g = gd99_coefficients(phi, e, chi);
  SimpleShearState s;
  s.t_star = 5.0 * std::numbers::pi * g.eta_star /
             (1152.0 * (1.0 - e * e) * phi * phi * chi * (1.0 + 3.0 * g.c_star / 32.0));
  s.pressure = phi * s.t_star * g.pressure_factor;
  s.shear_stress = 5.0 * std::sqrt(std::numbers::pi) / 96.0 * g.eta_star * std::sqrt(s.t_star);
  s.friction = s.shear_stress / s.pressure;
  return s;
}

SimpleShearState gd99_simple_shear(double phi, double e, const RadialDistribution& closure) {
  return gd99_simple_shear(phi, e, g0(closure, phi));
}

double gd99_temperature(double phi, double e, double chi) {
  return gd99_simple_shear(phi, e, chi).t_star;
}

double gd99_temperature(double phi, double e, const RadialDistribution& closure) {
  return gd99_simple_shear(phi, e, closure).t_star;
}

}  // namespace granular::theory
