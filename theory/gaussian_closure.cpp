#include "theory/gaussian_closure.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "theory/detail/checks.hpp"
#include "theory/numerics/gauss_legendre.hpp"
#include "theory/numerics/newton.hpp"
#include "theory/simple_shear.hpp"

namespace granular::theory {
namespace {

/// Collision directions on the quarter of the sphere that the symmetries of simple shear reduce
/// the integral to: the integrands are invariant under k -> -k and under k_z -> -k_z, so
/// k_z >= 0 and azimuth in [0, pi) carry weight 4 (exact for the symmetric product rule).
struct DirectionSet {
  std::vector<std::array<double, 3>> k;
  std::vector<double> w;
};

DirectionSet make_directions(const GaussianClosureOptions& options, std::string_view function) {
  if (options.polar_nodes < 2 || options.polar_nodes % 2 != 0) {
    detail::throw_invalid(function, "polar_nodes = " + std::to_string(options.polar_nodes) +
                                        " must be even and >= 2");
  }
  if (options.azimuthal_nodes < 2 || options.azimuthal_nodes % 2 != 0) {
    detail::throw_invalid(function, "azimuthal_nodes = " + std::to_string(options.azimuthal_nodes) +
                                        " must be even and >= 2");
  }
  const auto rule = numerics::gauss_legendre(options.polar_nodes, -1.0, 1.0);
  const int half_azimuth = options.azimuthal_nodes / 2;
  const double dphi = 2.0 * std::numbers::pi / options.azimuthal_nodes;
  DirectionSet set;
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
    const double ct = rule.nodes[i];
    if (ct <= 0.0) continue;  // GL nodes are symmetric; n even => no node at 0
    const double st = std::sqrt(1.0 - ct * ct);
    for (int j = 0; j < half_azimuth; ++j) {
      const double ph = j * dphi;
      set.k.push_back({st * std::cos(ph), st * std::sin(ph), ct});
      set.w.push_back(4.0 * rule.weights[i] * dphi);
    }
  }
  return set;
}

bool positive_definite(const ShearTensor& t) {
  return t.xx > 0.0 && t.yy > 0.0 && t.zz > 0.0 && t.xx * t.yy - t.xy * t.xy > 0.0;
}

GaussianCollisionMoments collision_moments(double e, const ShearTensor& theta1,
                                           const ShearTensor& theta2, double shift,
                                           const DirectionSet& directions) {
  const double beta = 0.5 * (1.0 + e);
  const double inv_sqrt2 = 1.0 / std::numbers::sqrt2;
  const double inv_sqrt2pi = 1.0 / std::sqrt(2.0 * std::numbers::pi);
  GaussianCollisionMoments out;
  ShearTensor& src = out.source;
  ShearTensor& pc = out.stress_transfer;
  const ShearTensor sum{theta1.xx + theta2.xx, theta1.yy + theta2.yy, theta1.zz + theta2.zz,
                        theta1.xy + theta2.xy};
  for (std::size_t q = 0; q < directions.k.size(); ++q) {
    const double kx = directions.k[q][0];
    const double ky = directions.k[q][1];
    const double kz = directions.k[q][2];
    const double w = directions.w[q];
    const double mu = -shift * kx * ky;
    const double v =
        kx * (sum.xx * kx + sum.xy * ky) + ky * (sum.xy * kx + sum.yy * ky) + sum.zz * kz * kz;
    const double sv = std::sqrt(v);
    const double t = mu / sv;
    const double cdf = 0.5 * std::erfc(-t * inv_sqrt2);
    const double pdf = std::exp(-0.5 * t * t) * inv_sqrt2pi;
    const double m0 = cdf;
    const double m1 = mu * cdf + sv * pdf;
    const double m2 = mu * m1 + v * m0;
    const double m3 = mu * m2 + 2.0 * v * m1;
    // d = theta1 k / v
    const double dx = (theta1.xx * kx + theta1.xy * ky) / v;
    const double dy = (theta1.xy * kx + theta1.yy * ky) / v;
    const double dz = theta1.zz * kz / v;
    const double a = -beta * (m3 - mu * m2) * w;
    const double b = beta * beta * m3 * w;
    src.xx += a * 2.0 * kx * dx + b * kx * kx;
    src.yy += a * 2.0 * ky * dy + b * ky * ky;
    src.zz += a * 2.0 * kz * dz + b * kz * kz;
    src.xy += a * (kx * dy + ky * dx) + b * kx * ky;
    pc.xx += w * m2 * kx * kx;
    pc.yy += w * m2 * ky * ky;
    pc.zz += w * m2 * kz * kz;
    pc.xy += w * m2 * kx * ky;
  }
  return out;
}

}  // namespace

GaussianCollisionMoments gaussian_collision_moments(double e, const ShearTensor& theta1,
                                                    const ShearTensor& theta2, double shift,
                                                    const GaussianClosureOptions& options) {
  constexpr std::string_view kFunction = "gaussian_collision_moments";
  detail::require_restitution(kFunction, e);
  detail::require_non_negative(kFunction, "shift gamma_dot*sigma", shift);
  if (!positive_definite(theta1) || !positive_definite(theta2)) {
    detail::throw_invalid(kFunction, "second-moment tensors must be positive definite");
  }
  return collision_moments(e, theta1, theta2, shift, make_directions(options, kFunction));
}

GaussianClosureResult gaussian_closure_simple_shear(double phi, double e, double chi,
                                                    const GaussianClosureOptions& options) {
  constexpr std::string_view kFunction = "gaussian_closure_simple_shear";
  detail::require_solid_fraction(kFunction, phi);
  detail::require_inelastic_restitution(kFunction, e);
  detail::require_contact_value(kFunction, chi);
  detail::require_positive(kFunction, "tolerance", options.tolerance);
  const DirectionSet directions = make_directions(options, kFunction);
  const double pi = std::numbers::pi;
  // C/(n m) = n sigma^2 chi I = (6 phi chi/pi) I in units theta^(3/2)/sigma (theta = sigma = 1).
  const double pre = 6.0 * phi * chi / pi;

  // Unknowns x = (s_xx, s_yy, s_xy, a): s = theta_ij/theta (trace 3), a = gamma_dot
  // sigma/sqrt(theta).
  const auto tensor = [](const Eigen::VectorXd& x) {
    return ShearTensor{x(0), x(1), 3.0 - x(0) - x(1), x(2)};
  };
  const auto residual = [&](const Eigen::VectorXd& x) {
    const ShearTensor s = tensor(x);
    const double a = x(3);
    const GaussianCollisionMoments m = collision_moments(e, s, s, a, directions);
    Eigen::VectorXd f(4);
    // Balances divided by pre, so that the residual is O(1) in both the dilute and dense limits.
    f(0) = m.source.xx - 2.0 * a * s.xy / pre;
    f(1) = m.source.yy;
    f(2) = m.source.xy - a * s.yy / pre;
    f(3) = m.source.zz;
    return f;
  };
  const auto admissible = [&](const Eigen::VectorXd& x) {
    return x(3) > 0.0 && positive_definite(tensor(x));
  };

  // Initial guess: LSJC temperature and the linear-Grad anisotropy (THEORY.md §1.4).
  Eigen::VectorXd x0(4);
  {
    const double t_lsjc = lsjc_temperature(phi, e, chi);
    const double a0 = 1.0 / std::sqrt(t_lsjc);
    const double s_yy =
        1.0 - (5.0 / 3.0) * (1.0 - e) / (3.0 - e) / (1.0 + 2.0 * (1.0 + e) * phi * chi);
    const double s_xx = 3.0 - 2.0 * s_yy;
    const double nu_eta =
        16.0 / 5.0 * std::sqrt(pi) * (6.0 * phi / pi) * chi * (1.0 + e) * (3.0 - e) / 4.0;
    double s_xy = -a0 * (1.0 + 0.4 * (1.0 + e) * (3.0 * e - 1.0) * phi * chi) / nu_eta;
    const double bound = 0.9 * std::sqrt(s_xx * s_yy);
    s_xy = std::clamp(s_xy, -bound, bound);
    x0 << s_xx, s_yy, s_xy, a0;
  }
  numerics::NewtonOptions newton;
  newton.residual_tolerance = options.tolerance;
  newton.step_tolerance = options.tolerance;
  newton.max_iterations = options.max_iterations;
  const numerics::NewtonResult solution = numerics::solve_newton(residual, x0, admissible, newton);
  if (!solution.converged) {
    detail::throw_failure(
        kFunction, "Newton iteration did not converge at phi = " + detail::format_number(phi) +
                       ", e = " + detail::format_number(e) +
                       ", g0 = " + detail::format_number(chi) + " (residual " +
                       detail::format_number(solution.residual_norm) + " after " +
                       std::to_string(solution.iterations) + " iterations)");
  }

  const ShearTensor s = tensor(solution.x);
  const double a = solution.x(3);
  GaussianClosureResult r;
  r.reduced_shear_rate = a;
  r.t_star = 1.0 / (a * a);
  r.iterations = solution.iterations;
  r.residual = solution.residual_norm;
  r.temperature = {s.xx * r.t_star, s.yy * r.t_star, s.zz * r.t_star, s.xy * r.t_star};
  r.kinetic_stress = {phi * r.temperature.xx, phi * r.temperature.yy, phi * r.temperature.zz,
                      phi * r.temperature.xy};
  const GaussianCollisionMoments m = collision_moments(e, s, s, a, directions);
  // P^c/(rho_p sigma^2 gamma_dot^2) = (1+e)(6 phi^2 chi/(4 pi)) J T*   (J evaluated at theta = 1).
  const double pc = (1.0 + e) * 6.0 * phi * phi * chi / (4.0 * pi) * r.t_star;
  r.collisional_stress = {pc * m.stress_transfer.xx, pc * m.stress_transfer.yy,
                          pc * m.stress_transfer.zz, pc * m.stress_transfer.xy};
  r.stress = {
      r.kinetic_stress.xx + r.collisional_stress.xx, r.kinetic_stress.yy + r.collisional_stress.yy,
      r.kinetic_stress.zz + r.collisional_stress.zz, r.kinetic_stress.xy + r.collisional_stress.xy};
  r.pressure = r.stress.trace() / 3.0;
  r.normal_stress_difference_1 = r.stress.xx - r.stress.yy;
  r.normal_stress_difference_2 = r.stress.yy - r.stress.zz;
  r.friction = -r.stress.xy / r.pressure;
  return r;
}

GaussianClosureResult gaussian_closure_simple_shear(double phi, double e,
                                                    const RadialDistribution& closure,
                                                    const GaussianClosureOptions& options) {
  return gaussian_closure_simple_shear(phi, e, g0(closure, phi), options);
}

}  // namespace granular::theory
