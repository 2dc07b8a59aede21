#include "theory/mixture.hpp"

#include <cmath>
#include <numbers>

#include "theory/detail/checks.hpp"

namespace granular::theory {

GradMixtureRelaxation grad_mixture_relaxation(double e) {
  detail::require_restitution("grad_mixture_relaxation", e);
  return {10.0 / 3.0 + (3.0 - e), (3.0 - e) - 10.0 / 3.0};
}

double grad_gradient_deviator(double e) {
  detail::require_restitution("grad_gradient_deviator", e);
  return -(5.0 / 3.0) * (1.0 - e) / (3.0 - e);
}

BinaryMixtureCoefficients binary_mixture_coefficients(double phi, double e, double chi,
                                                      double t_star) {
  constexpr std::string_view kFunction = "binary_mixture_coefficients";
  detail::require_solid_fraction(kFunction, phi);
  detail::require_restitution(kFunction, e);
  detail::require_contact_value(kFunction, chi);
  detail::require_positive(kFunction, "T*", t_star);
  const double pc = phi * chi;
  BinaryMixtureCoefficients c;
  c.drag_frequency = 8.0 * (1.0 + e) * pc * std::sqrt(t_star) / std::sqrt(std::numbers::pi);
  c.self_diffusion = t_star / c.drag_frequency;
  c.thermal_diffusion = c.self_diffusion * (1.0 + 2.0 * (1.0 + e) * pc);
  c.mobility = 1.0 / c.drag_frequency;
  c.potential = grad_gradient_deviator(e) * t_star * (1.0 + 0.8 * (1.0 + e) * pc);
  c.effective_diffusion = c.self_diffusion + c.mobility * c.potential;
  return c;
}

}  // namespace granular::theory
