#pragma once
/// @file newton.hpp
/// Internal (theory/*.cpp only): damped Newton iteration for small nonlinear systems F(x) = 0,
/// with a forward-difference Jacobian (Eigen LU), backtracking on ||F||_inf and an admissibility
/// predicate (e.g. positive-definite second moments). The caller must check `converged`.
#include <Eigen/Core>
#include <functional>

namespace granular::theory::numerics {

struct NewtonOptions {
  double residual_tolerance = 1e-12;  ///< stop when ||F||_inf <= this ...
  double step_tolerance = 1e-12;  ///< ... and the last step satisfies ||dx||_inf <= this*(1+||x||)
  int max_iterations = 60;
  double difference_step = 1e-7;  ///< relative forward-difference step for the Jacobian
};

struct NewtonResult {
  Eigen::VectorXd x;
  double residual_norm = 0.0;  ///< ||F(x)||_inf at the returned x
  int iterations = 0;
  bool converged = false;
};

using NewtonResidual = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;
using NewtonAdmissible = std::function<bool(const Eigen::VectorXd&)>;

NewtonResult solve_newton(const NewtonResidual& residual, const Eigen::VectorXd& x0,
                          const NewtonAdmissible& admissible, const NewtonOptions& options);

}  // namespace granular::theory::numerics
