#include "theory/diffusion.hpp"

#include <cmath>
#include <numbers>

#include "theory/detail/checks.hpp"

namespace granular::theory {
namespace {

void check(std::string_view function, double phi, double e, double chi) {
  detail::require_solid_fraction(function, phi);
  detail::require_restitution(function, e);
  detail::require_contact_value(function, chi);
}

const double kSqrtPi = std::sqrt(std::numbers::pi);

}  // namespace

double self_diffusion_steady_reduced(double phi, double e, double chi) {
  check("self_diffusion_steady_reduced", phi, e, chi);
  return kSqrtPi / (8.0 * (1.0 + e) * phi * chi);
}

double self_diffusion_shear(double phi, double e, double chi, double t_star) {
  constexpr std::string_view kFunction = "self_diffusion_shear";
  check(kFunction, phi, e, chi);
  detail::require_positive(kFunction, "T*", t_star);
  return kSqrtPi * std::sqrt(t_star) / (8.0 * (1.0 + e) * phi * chi);
}

double self_diffusion_lateral_seed(double phi, double e, double chi, double t_gradient_star) {
  constexpr std::string_view kFunction = "self_diffusion_lateral_seed";
  check(kFunction, phi, e, chi);
  detail::require_positive(kFunction, "T*_z", t_gradient_star);
  return kSqrtPi * std::sqrt(t_gradient_star) / (8.0 * (1.0 + e) * phi * chi);
}

double self_diffusion_gradient_grad(double phi, double e, double chi, double t_star,
                                    double t_gradient_star) {
  constexpr std::string_view kFunction = "self_diffusion_gradient_grad";
  check(kFunction, phi, e, chi);
  detail::require_positive(kFunction, "T*", t_star);
  detail::require_positive(kFunction, "T*_yy", t_gradient_star);
  return kSqrtPi * t_gradient_star / (8.0 * (1.0 + e) * phi * chi * std::sqrt(t_star));
}

double self_diffusion_hcs_reduced(double phi, double e, double chi) {
  check("self_diffusion_hcs_reduced", phi, e, chi);
  return kSqrtPi / (4.0 * (1.0 + e) * (1.0 + e) * phi * chi);
}

double self_diffusion_chapman_enskog_reduced(double phi, double chi) {
  constexpr std::string_view kFunction = "self_diffusion_chapman_enskog_reduced";
  detail::require_solid_fraction(kFunction, phi);
  detail::require_contact_value(kFunction, chi);
  return kSqrtPi / (16.0 * phi * chi);
}

double self_diffusion_dilute_reduced(double phi) {
  detail::require_solid_fraction("self_diffusion_dilute_reduced", phi);
  return kSqrtPi / (16.0 * phi);
}

}  // namespace granular::theory
