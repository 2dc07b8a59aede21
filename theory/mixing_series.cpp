#include "theory/mixing_series.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "theory/detail/checks.hpp"

namespace granular::theory {

double mixing_slowest_mode_rate(MixingGeometry geometry, double d_star, double sigma_star) {
  constexpr std::string_view kFunction = "mixing_slowest_mode_rate";
  detail::require_positive(kFunction, "D*", d_star);
  detail::require_open(kFunction, "sigma* = sigma/L_z", sigma_star, 0.0, 1.0);
  const double pi2 = std::numbers::pi * std::numbers::pi;
  const double base = pi2 * sigma_star * sigma_star * d_star;
  return geometry == MixingGeometry::periodic ? 4.0 * base : base;
}

SeriesValue fickian_mixing_fraction(MixingGeometry geometry, double z_star, double t_star,
                                    double d_star, double sigma_star, double tolerance,
                                    int max_terms) {
  constexpr std::string_view kFunction = "fickian_mixing_fraction";
  detail::require_finite(kFunction, "z*", z_star);
  if (!(z_star >= -0.5 && z_star <= 0.5)) {
    detail::throw_invalid(
        kFunction, "z* = " + detail::format_number(z_star) + " outside [-1/2, 1/2] (z* = z/L_z)");
  }
  detail::require_non_negative(kFunction, "t*", t_star);
  detail::require_positive(kFunction, "tolerance", tolerance);
  if (max_terms < 1) detail::throw_invalid(kFunction, "max_terms must be >= 1");
  const double a = mixing_slowest_mode_rate(geometry, d_star, sigma_star) * t_star;
  const double pi = std::numbers::pi;
  const double wave = geometry == MixingGeometry::periodic ? 2.0 * pi : pi;

  SeriesValue out;
  if (t_star == 0.0) {
    // Exact initial step. The interfaces are z* = 0 and (periodic only) z* = +-1/2.
    const bool interface =
        z_star == 0.0 || (geometry == MixingGeometry::periodic && std::abs(z_star) == 0.5);
    out.value = interface ? 0.5 : (z_star > 0.0 ? 1.0 : 0.0);
    return out;
  }
  const auto tail_bound = [a, pi](double n) {
    return 2.0 / (n * pi) * std::exp(-a * n * n) / (-std::expm1(-4.0 * a * n));
  };
  double sum = 0.5;
  double n = 1.0;
  for (int k = 0; k < max_terms; ++k, n += 2.0) {
    sum += 2.0 / (n * pi) * std::sin(n * wave * z_star) * std::exp(-a * n * n);
    ++out.terms;
    const double bound = tail_bound(n + 2.0);
    if (bound <= tolerance) {
      out.value = sum;
      out.error_bound = bound;
      return out;
    }
  }
  detail::throw_failure(kFunction, "tolerance " + detail::format_number(tolerance) +
                                       " not reached with " + std::to_string(max_terms) +
                                       " terms at t* = " + detail::format_number(t_star) +
                                       " (decay constant " + detail::format_number(a) + ")");
}

}  // namespace granular::theory
