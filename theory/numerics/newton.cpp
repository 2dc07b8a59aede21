#include "theory/numerics/newton.hpp"

#include <Eigen/LU>
#include <cmath>

namespace granular::theory::numerics {

NewtonResult solve_newton(const NewtonResidual& residual, const Eigen::VectorXd& x0,
                          const NewtonAdmissible& admissible, const NewtonOptions& options) {
  NewtonResult result;
  Eigen::VectorXd x = x0;
  Eigen::VectorXd f = residual(x);
  double norm = f.lpNorm<Eigen::Infinity>();
  const Eigen::Index n = x.size();
  Eigen::MatrixXd jacobian(f.size(), n);
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    result.iterations = iteration;
    for (Eigen::Index j = 0; j < n; ++j) {
      Eigen::VectorXd xh = x;
      const double h = options.difference_step * std::max(1.0, std::abs(x(j)));
      xh(j) += h;
      jacobian.col(j) = (residual(xh) - f) / h;
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(jacobian);
    if (!lu.isInvertible()) break;
    const Eigen::VectorXd step = -lu.solve(f);
    if (!step.allFinite()) break;
    // Backtracking: accept the first damping that keeps x admissible and reduces ||F||.
    double lambda = 1.0;
    bool accepted = false;
    Eigen::VectorXd x_new;
    Eigen::VectorXd f_new;
    double norm_new = norm;
    for (int trial = 0; trial < 30; ++trial, lambda *= 0.5) {
      x_new = x + lambda * step;
      if (!admissible(x_new)) continue;
      f_new = residual(x_new);
      norm_new = f_new.lpNorm<Eigen::Infinity>();
      if (std::isfinite(norm_new) && (norm_new < norm || norm_new <= options.residual_tolerance)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    const double step_norm = (lambda * step).lpNorm<Eigen::Infinity>();
    x = x_new;
    f = f_new;
    norm = norm_new;
    if (norm <= options.residual_tolerance &&
        step_norm <= options.step_tolerance * (1.0 + x.lpNorm<Eigen::Infinity>())) {
      result.converged = true;
      break;
    }
  }
  result.x = x;
  result.residual_norm = norm;
  return result;
}

}  // namespace granular::theory::numerics
