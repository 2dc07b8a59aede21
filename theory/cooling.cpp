#include "theory/cooling.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "theory/detail/checks.hpp"

namespace granular::theory {

double hcs_sonine_a2(double e) {
  detail::require_restitution("hcs_sonine_a2", e);
  return 16.0 * (1.0 - e) * (1.0 - 2.0 * e * e) / (81.0 - 17.0 * e + 30.0 * e * e * (1.0 - e));
}

double enskog_cooling_rate(double phi, double e, double chi, double theta, double sigma,
                           bool sonine_correction) {
  constexpr std::string_view kFunction = "enskog_cooling_rate";
  detail::require_solid_fraction(kFunction, phi);
  detail::require_restitution(kFunction, e);
  detail::require_contact_value(kFunction, chi);
  detail::require_positive(kFunction, "temperature theta", theta);
  detail::require_positive(kFunction, "diameter sigma", sigma);
  const double correction = sonine_correction ? 1.0 + 3.0 * hcs_sonine_a2(e) / 16.0 : 1.0;
  return 8.0 / std::sqrt(std::numbers::pi) * (1.0 - e * e) * phi * chi * std::sqrt(theta) / sigma *
         correction;
}

double enskog_collision_frequency(double phi, double chi, double theta, double sigma) {
  constexpr std::string_view kFunction = "enskog_collision_frequency";
  detail::require_solid_fraction(kFunction, phi);
  detail::require_contact_value(kFunction, chi);
  detail::require_positive(kFunction, "temperature theta", theta);
  detail::require_positive(kFunction, "diameter sigma", sigma);
  return 24.0 / std::sqrt(std::numbers::pi) * phi * chi * std::sqrt(theta) / sigma;
}

HaffCooling haff_cooling(double phi, double e, double chi, double theta0, double sigma, double t,
                         bool sonine_correction) {
  constexpr std::string_view kFunction = "haff_cooling";
  detail::require_non_negative(kFunction, "time t", t);
  const double zeta0 = enskog_cooling_rate(phi, e, chi, theta0, sigma, sonine_correction);
  const double omega0 = enskog_collision_frequency(phi, chi, theta0, sigma);
  HaffCooling out;
  if (zeta0 == 0.0) {  // elastic: no cooling
    out.temperature = theta0;
    out.haff_time = std::numeric_limits<double>::infinity();
    out.cooling_rate = 0.0;
    out.collisions_per_particle = omega0 * t;
    return out;
  }
  out.haff_time = 2.0 / zeta0;
  const double s = 1.0 + t / out.haff_time;
  out.temperature = theta0 / (s * s);
  out.cooling_rate = zeta0 / s;
  out.collisions_per_particle = omega0 * out.haff_time * std::log1p(t / out.haff_time);
  return out;
}

double haff_temperature_per_collision(double e, double theta0, double tau) {
  constexpr std::string_view kFunction = "haff_temperature_per_collision";
  detail::require_restitution(kFunction, e);
  detail::require_positive(kFunction, "temperature theta0", theta0);
  detail::require_non_negative(kFunction, "collisions per particle tau", tau);
  return theta0 * std::exp(-(1.0 - e * e) * tau / 3.0);
}

}  // namespace granular::theory
