#include "theory/drift_diffusion.hpp"

#include <cmath>
#include <span>
#include <string>

#include "theory/detail/checks.hpp"
#include "theory/numerics/cvode_bdf.hpp"

namespace granular::theory {
namespace {

constexpr std::string_view kSolve = "solve_drift_diffusion";

/// Face weights of the scheme: J_{i+1/2} = -(alpha_f rho_{i+1} - beta_f rho_i)/h.
struct Discretisation {
  int n = 0;
  double h = 0.0;
  bool periodic = false;
  std::vector<double> centres;
  std::vector<double> alpha;  ///< per face f = 0..n-1 (face f between cell f and f+1; for walls
  std::vector<double> beta;   ///< the last face (n-1) is unused)
};

double evaluate(const Profile& p, double z, std::string_view name, bool positive) {
  const double value = p(z);
  if (!std::isfinite(value) || (positive && !(value > 0.0))) {
    detail::throw_invalid(kSolve,
                          std::string(name) + "(" + detail::format_number(z) +
                              ") = " + detail::format_number(value) +
                              (positive ? " must be positive and finite" : " is not finite"));
  }
  return value;
}

Discretisation discretise(const DriftDiffusionProblem& problem, std::string_view function) {
  if (problem.cells < 4) detail::throw_invalid(function, "cells must be >= 4");
  detail::require_finite(function, "z_min", problem.z_min);
  detail::require_finite(function, "z_max", problem.z_max);
  if (!(problem.z_max > problem.z_min)) detail::throw_invalid(function, "z_max must exceed z_min");
  const auto& p = problem.profiles;
  if (!p.temperature || !p.diffusion) {
    detail::throw_invalid(function, "the temperature and diffusion profiles are required");
  }
  Discretisation d;
  d.n = problem.cells;
  d.h = (problem.z_max - problem.z_min) / d.n;
  d.periodic = problem.boundary == DriftDiffusionBoundary::periodic;
  const auto n = static_cast<std::size_t>(d.n);
  d.centres.resize(n);
  std::vector<double> log_t(n);
  std::vector<double> u(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    d.centres[i] = problem.z_min + (static_cast<double>(i) + 0.5) * d.h;
    log_t[i] = std::log(evaluate(p.temperature, d.centres[i], "T*", true));
    if (p.potential) u[i] = evaluate(p.potential, d.centres[i], "U*", false);
  }
  d.alpha.assign(n, 0.0);
  d.beta.assign(n, 0.0);
  const std::size_t faces = d.periodic ? n : n - 1;
  for (std::size_t f = 0; f < faces; ++f) {
    const std::size_t right = (f + 1) % n;
    const double z = problem.z_min + static_cast<double>(f + 1) * d.h;
    const double diff = evaluate(p.diffusion, z, "D*", true);
    const double thermal =
        p.thermal_diffusion ? evaluate(p.thermal_diffusion, z, "D_T*", false) : diff;
    const double mobility = p.mobility ? evaluate(p.mobility, z, "B*", false) : 0.0;
    if (mobility < 0.0) {
      detail::throw_invalid(function, "B*(" + detail::format_number(z) + ") < 0");
    }
    const double dlog_t = log_t[right] - log_t[f];
    d.alpha[f] = diff + 0.5 * thermal * dlog_t + mobility * u[right];
    d.beta[f] = diff - 0.5 * thermal * dlog_t + mobility * u[f];
    const double effective_left = diff + mobility * u[f];
    const double effective_right = diff + mobility * u[right];
    if (!(effective_left > 0.0) || !(effective_right > 0.0)) {
      detail::throw_invalid(function, "D* + B* U* <= 0 near z* = " + detail::format_number(z) +
                                          ": backward diffusion, the drift-diffusion problem is "
                                          "ill-posed for these profiles");
    }
    if (!(d.alpha[f] > 0.0) || !(d.beta[f] > 0.0)) {
      detail::throw_invalid(function,
                            "grid too coarse for the drift near z* = " + detail::format_number(z) +
                                " (negative face weight, cell Peclet number > 2): use "
                                "more cells than " +
                                std::to_string(d.n));
    }
  }
  return d;
}

}  // namespace

DriftDiffusionSolution solve_drift_diffusion(const DriftDiffusionProblem& problem) {
  const Discretisation d = discretise(problem, kSolve);
  if (!problem.initial_density) detail::throw_invalid(kSolve, "initial_density is required");
  detail::require_positive(kSolve, "relative_tolerance", problem.relative_tolerance);
  detail::require_positive(kSolve, "absolute_tolerance", problem.absolute_tolerance);
  double previous = 0.0;
  for (std::size_t k = 0; k < problem.output_times.size(); ++k) {
    const double t = problem.output_times[k];
    detail::require_non_negative(kSolve, "output time", t);
    if (k > 0 && !(t > previous)) {
      detail::throw_invalid(kSolve, "output_times must be strictly increasing");
    }
    previous = t;
  }
  const auto n = static_cast<std::size_t>(d.n);

  // Cell averages of the initial density, 4-point Gauss-Legendre per cell.
  constexpr double kNodes[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                0.8611363115940526};
  constexpr double kWeights[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                  0.3478548451374538};
  std::vector<double> rho0(n);
  for (std::size_t i = 0; i < n; ++i) {
    double avg = 0.0;
    for (int q = 0; q < 4; ++q) {
      const double z = d.centres[i] + 0.5 * d.h * kNodes[q];
      const double value = problem.initial_density(z);
      if (!std::isfinite(value) || value < 0.0) {
        detail::throw_invalid(kSolve, "initial density(" + detail::format_number(z) +
                                          ") = " + detail::format_number(value) + " must be >= 0");
      }
      avg += 0.5 * kWeights[q] * value;
    }
    rho0[i] = avg;
  }

  const double inv_h2 = 1.0 / (d.h * d.h);
  const auto rhs = [&d, n, inv_h2](double /*t*/, std::span<const double> rho,
                                   std::span<double> out) {
    // Flux J_f = -(alpha_f rho_right - beta_f rho_left)/h; d rho_i/dt = -(J_{i+1/2} - J_{i-1/2})/h.
    for (std::size_t i = 0; i < n; ++i) out[i] = 0.0;
    const std::size_t faces = d.periodic ? n : n - 1;
    for (std::size_t f = 0; f < faces; ++f) {
      const std::size_t right = (f + 1) % n;
      const double flux_h = -(d.alpha[f] * rho[right] - d.beta[f] * rho[f]) * inv_h2;
      out[f] -= flux_h;
      out[right] += flux_h;
    }
  };
  const auto amount = [&d](const std::vector<double>& rho) {
    double s = 0.0;
    for (double r : rho) s += r;
    return s * d.h;
  };

  DriftDiffusionSolution solution;
  solution.z = d.centres;
  solution.times = problem.output_times;
  numerics::CvodeBdf integrator(rhs, rho0, 0.0, problem.relative_tolerance,
                                problem.absolute_tolerance, d.periodic ? -1 : 1, 1'000'000);
  for (double t : problem.output_times) {
    if (t > 0.0) integrator.advance(t);
    auto rho = t > 0.0 ? integrator.state() : rho0;
    solution.amount.push_back(amount(rho));
    solution.density.push_back(std::move(rho));
  }
  solution.steps = integrator.steps();
  solution.rhs_evaluations = integrator.rhs_evaluations();
  return solution;
}

std::vector<double> drift_diffusion_discrete_steady_state(const DriftDiffusionProblem& problem,
                                                          double total_amount) {
  constexpr std::string_view kFunction = "drift_diffusion_discrete_steady_state";
  if (problem.boundary != DriftDiffusionBoundary::no_flux_walls) {
    detail::throw_invalid(kFunction, "a zero-flux steady state exists only with no-flux walls");
  }
  detail::require_positive(kFunction, "total amount", total_amount);
  const Discretisation d = discretise(problem, kFunction);
  const auto n = static_cast<std::size_t>(d.n);
  // Zero flux on every face: rho_{i+1} = rho_i beta_f/alpha_f (computed in logs for range).
  std::vector<double> log_rho(n, 0.0);
  for (std::size_t f = 0; f + 1 < n; ++f) {
    log_rho[f + 1] = log_rho[f] + std::log(d.beta[f]) - std::log(d.alpha[f]);
  }
  double max_log = log_rho[0];
  for (double v : log_rho) max_log = std::max(max_log, v);
  std::vector<double> rho(n);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    rho[i] = std::exp(log_rho[i] - max_log);
    sum += rho[i];
  }
  for (double& r : rho) r *= total_amount / (sum * d.h);
  return rho;
}

}  // namespace granular::theory
