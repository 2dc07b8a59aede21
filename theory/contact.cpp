#include "theory/contact.hpp"

#include <algorithm>
#include <boost/math/special_functions/beta.hpp>
#include <cmath>
#include <numbers>
#include <span>

#include "theory/detail/checks.hpp"
#include "theory/numerics/erk_dormand_prince.hpp"

namespace granular::theory {

double hertz_contact_time_coefficient() {
  // T_c = 2 (delta_max/V) ∫_0^1 dx/sqrt(1 - x^(5/2)) and ∫ = (2/5) B(2/5, 1/2);
  // delta_max/V = (5/4)^(2/5) (mu/K)^(2/5) V^(-1/5).
  return 2.0 * std::pow(1.25, 0.4) * 0.4 * boost::math::beta(0.4, 0.5);
}

HertzImpact hertz_impact(double reduced_mass, double stiffness, double impact_speed) {
  constexpr std::string_view kFunction = "hertz_impact";
  detail::require_positive(kFunction, "reduced mass", reduced_mass);
  detail::require_positive(kFunction, "stiffness K", stiffness);
  detail::require_positive(kFunction, "impact speed V", impact_speed);
  HertzImpact h;
  h.max_overlap =
      std::pow(5.0 * reduced_mass * impact_speed * impact_speed / (4.0 * stiffness), 0.4);
  h.peak_force = stiffness * std::pow(h.max_overlap, 1.5);
  h.contact_time = hertz_contact_time_coefficient() * std::pow(reduced_mass / stiffness, 0.4) *
                   std::pow(impact_speed, -0.2);
  return h;
}

double hertz_stiffness(double effective_modulus, double effective_radius) {
  constexpr std::string_view kFunction = "hertz_stiffness";
  detail::require_positive(kFunction, "effective modulus E*", effective_modulus);
  detail::require_positive(kFunction, "effective radius R*", effective_radius);
  return 4.0 / 3.0 * effective_modulus * std::sqrt(effective_radius);
}

namespace {
double effective_modulus_same_material(std::string_view function, double e_modulus, double nu) {
  detail::require_positive(function, "Young's modulus E", e_modulus);
  detail::require_closed_open(function, "Poisson ratio nu", nu, 0.0, 0.5);
  return e_modulus / (2.0 * (1.0 - nu * nu));
}
}  // namespace

double hertz_stiffness_identical_spheres(double youngs_modulus, double poisson_ratio,
                                         double sigma) {
  constexpr std::string_view kFunction = "hertz_stiffness_identical_spheres";
  const double e_star = effective_modulus_same_material(kFunction, youngs_modulus, poisson_ratio);
  detail::require_positive(kFunction, "diameter sigma", sigma);
  return hertz_stiffness(e_star, sigma / 4.0);
}

double hertz_stiffness_sphere_flat(double youngs_modulus, double poisson_ratio, double sigma) {
  constexpr std::string_view kFunction = "hertz_stiffness_sphere_flat";
  const double e_star = effective_modulus_same_material(kFunction, youngs_modulus, poisson_ratio);
  detail::require_positive(kFunction, "diameter sigma", sigma);
  return hertz_stiffness(e_star, sigma / 2.0);
}

SpringDashpot kelvin_closed_form(double reduced_mass, double stiffness, double damping) {
  constexpr std::string_view kFunction = "kelvin_closed_form";
  detail::require_positive(kFunction, "reduced mass", reduced_mass);
  detail::require_positive(kFunction, "stiffness k", stiffness);
  detail::require_non_negative(kFunction, "damping c", damping);
  const double half_rate = damping / (2.0 * reduced_mass);
  const double omega2 = stiffness / reduced_mass - half_rate * half_rate;
  if (!(omega2 > 0.0)) {
    detail::throw_invalid(
        kFunction, "over-damped contact (c^2 >= 4 k mu: c = " + detail::format_number(damping) +
                       " kg/s, k = " + detail::format_number(stiffness) +
                       " N/m, mu = " + detail::format_number(reduced_mass) +
                       " kg): the overlap never returns to zero");
  }
  SpringDashpot s;
  s.contact_time = std::numbers::pi / std::sqrt(omega2);
  s.restitution = std::exp(-half_rate * s.contact_time);
  return s;
}

SpringDashpot linear_spring_dashpot(double k_n, double gamma_n, double mass) {
  constexpr std::string_view kFunction = "linear_spring_dashpot";
  detail::require_positive(kFunction, "particle mass m", mass);
  detail::require_non_negative(kFunction, "gamma_n", gamma_n);
  // F = k_n delta + (1/2) m gamma_n delta_dot with reduced mass m/2.
  return kelvin_closed_form(0.5 * mass, k_n, 0.5 * mass * gamma_n);
}

double sphere_mass(double density, double sigma) {
  constexpr std::string_view kFunction = "sphere_mass";
  detail::require_positive(kFunction, "density", density);
  detail::require_positive(kFunction, "diameter sigma", sigma);
  return density * std::numbers::pi * sigma * sigma * sigma / 6.0;
}

double HertzDampingCoefficient::operator()(double impact_speed) const {
  constexpr std::string_view kFunction = "HertzDampingCoefficient";
  detail::require_positive(kFunction, "reference speed V0", reference_speed);
  detail::require_non_negative(kFunction, "impact speed V", impact_speed);
  const double x = impact_speed / reference_speed;
  return c1 * std::pow(x, p1) + c2 * std::pow(x, p2);
}

NormalForceLaw linear_kelvin_law(double stiffness, double damping) {
  detail::require_positive("linear_kelvin_law", "stiffness k", stiffness);
  detail::require_non_negative("linear_kelvin_law", "damping c", damping);
  return [stiffness, damping](double overlap, double overlap_rate, double /*impact_speed*/) {
    return stiffness * overlap + damping * overlap_rate;
  };
}

NormalForceLaw damped_hertz_law(double stiffness, const HertzDampingCoefficient& damping) {
  detail::require_positive("damped_hertz_law", "stiffness K", stiffness);
  detail::require_positive("damped_hertz_law", "reference speed V0", damping.reference_speed);
  return [stiffness, damping](double overlap, double overlap_rate, double impact_speed) {
    const double elastic = std::copysign(stiffness * std::pow(std::abs(overlap), 1.5), overlap);
    return elastic + damping(impact_speed) * overlap_rate;
  };
}

NormalForceLaw hertz_law(double stiffness) {
  detail::require_positive("hertz_law", "stiffness K", stiffness);
  return [stiffness](double overlap, double /*overlap_rate*/, double /*impact_speed*/) {
    return std::copysign(stiffness * std::pow(std::abs(overlap), 1.5), overlap);
  };
}

namespace {

/// Characteristic overlap: F(delta, 0, V) delta = mu V^2 (elastic energy ~ impact energy), found by
/// doubling and log-space bisection; the law's elastic part must be repulsive and increasing.
double characteristic_overlap(const NormalForceLaw& law, double mu, double v,
                              std::string_view function) {
  const double target = mu * v * v;
  const auto work = [&](double d) { return law(d, 0.0, v) * d; };
  double lo = 1e-30;
  double hi = lo;
  while (!(work(hi) >= target)) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e30 || !std::isfinite(work(hi))) {
      detail::throw_invalid(function,
                            "the force law has no repulsive elastic part F(delta, 0, V) that can "
                            "stop the impact (no characteristic overlap found)");
    }
  }
  for (int i = 0; i < 200 && hi / lo > 1.0 + 1e-12; ++i) {
    const double mid = std::sqrt(lo * hi);
    (work(mid) >= target ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

ContactResult integrate_contact(const NormalForceLaw& law, double reduced_mass, double impact_speed,
                                const ContactOptions& options) {
  constexpr std::string_view kFunction = "integrate_contact";
  if (!law) detail::throw_invalid(kFunction, "empty force law");
  detail::require_positive(kFunction, "reduced mass", reduced_mass);
  detail::require_positive(kFunction, "impact speed V", impact_speed);
  detail::require_open(kFunction, "relative_tolerance", options.relative_tolerance, 0.0, 1e-3);
  if (options.samples < 10) detail::throw_invalid(kFunction, "samples must be >= 10");
  detail::require_positive(kFunction, "max_duration_factor", options.max_duration_factor);

  const double mu = reduced_mass;
  const double v = impact_speed;
  const double tau = characteristic_overlap(law, mu, v, kFunction) / v;
  const double length = v * tau;
  // Scaled variables: t^ = t/tau, d = delta/(V tau), w = delta_dot/V.
  const auto force = [&](double d, double w) { return law(length * d, v * w, v); };
  const auto rhs = [&](double /*t*/, std::span<const double> y, std::span<double> dy) {
    dy[0] = y[1];
    dy[1] = -force(y[0], y[1]) * tau / (mu * v);
  };
  const double atol = options.relative_tolerance * 1e-2;
  constexpr long kMaxSteps = 2'000'000;

  ContactResult result;
  result.time_scale = tau;

  // Pass 1: locate the end of contact (and the maximum overlap) by root finding.
  numerics::ErkDormandPrince pass1(rhs, {0.0, 1.0}, 0.0, options.relative_tolerance, atol,
                                   kMaxSteps);
  const bool force_end = options.end == EndOfContact::force_zero;
  pass1.set_roots(2,
                  [&](double /*t*/, std::span<const double> y, std::span<double> g) {
                    g[0] = force_end ? force(y[0], y[1]) * tau / (mu * v) : y[0];
                    g[1] = y[1];
                  },
                  {-1, -1});
  const double t_max = options.max_duration_factor;
  double t_end = -1.0;
  double w_end = 0.0;
  double d_max = -1.0;
  while (true) {
    const auto step = pass1.advance(t_max);
    if (!step.root_found) break;
    const auto y = pass1.state();
    if (step.roots[1] != 0 && d_max < 0.0) d_max = y[0];
    if (step.roots[0] != 0) {
      t_end = step.t;
      w_end = y[1];
      break;
    }
  }
  result.steps = pass1.steps();
  if (t_end < 0.0) {
    detail::throw_failure(kFunction, "contact did not end within " +
                                         detail::format_number(t_max * tau) +
                                         " s (over-damped or sticking force law)");
  }
  result.contact_time = t_end * tau;
  result.restitution = -w_end;

  // Pass 2: uniform samples of the force over the contact for the peak force (and the curve).
  numerics::ErkDormandPrince pass2(rhs, {0.0, 1.0}, 0.0, options.relative_tolerance, atol,
                                   kMaxSteps);
  const int n = options.samples;
  std::vector<double> f(static_cast<std::size_t>(n + 1));
  std::vector<double> d_samples(f.size());
  std::vector<double> w_samples(f.size());
  f[0] = force(0.0, 1.0);
  d_samples[0] = 0.0;
  w_samples[0] = 1.0;
  for (int k = 1; k <= n; ++k) {
    pass2.advance(t_end * k / n);
    const auto y = pass2.state();
    const auto i = static_cast<std::size_t>(k);
    d_samples[i] = y[0];
    w_samples[i] = y[1];
    f[i] = force(y[0], y[1]);
  }
  result.steps += pass2.steps();
  const auto it = std::max_element(f.begin(), f.end());
  const auto k = static_cast<std::size_t>(it - f.begin());
  double peak = *it;
  if (k > 0 && k + 1 < f.size()) {  // vertex of the parabola through three samples
    const double denom = f[k - 1] - 2.0 * f[k] + f[k + 1];
    if (denom < 0.0) peak = f[k] - 0.125 * (f[k + 1] - f[k - 1]) * (f[k + 1] - f[k - 1]) / denom;
  }
  result.peak_force = peak;
  if (d_max < 0.0) d_max = *std::max_element(d_samples.begin(), d_samples.end());
  result.max_overlap = d_max * length;
  if (options.record_curve) {
    result.curve.reserve(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      result.curve.push_back({t_end * tau * static_cast<double>(i) / n, d_samples[i] * length,
                              w_samples[i] * v, f[i]});
    }
  }
  return result;
}

}  // namespace granular::theory
