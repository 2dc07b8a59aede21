#pragma once
/// @file cvode_bdf.hpp
/// Internal (theory/*.cpp only): CVODE (SUNDIALS 6.4) variable-order BDF integrator for stiff
/// method-of-lines systems, with a dense or banded direct linear solver and a difference-quotient
/// Jacobian. Callback exceptions are caught inside the C callback and rethrown from advance().
#include <exception>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace granular::theory::numerics {

class CvodeBdf {
 public:
  /// ydot = f(t, y); y and ydot have the system size.
  using Rhs = std::function<void(double t, std::span<const double> y, std::span<double> ydot)>;

  /// half_bandwidth < 0 selects the dense solver; otherwise a band solver with mu = ml =
  /// half_bandwidth.
  CvodeBdf(Rhs rhs, const std::vector<double>& y0, double t0, double relative_tolerance,
           double absolute_tolerance, int half_bandwidth, long max_steps);
  ~CvodeBdf();
  CvodeBdf(const CvodeBdf&) = delete;
  CvodeBdf& operator=(const CvodeBdf&) = delete;

  /// Integrates to t_out (CV_NORMAL, interpolated output). Throws std::runtime_error on failure.
  void advance(double t_out);
  [[nodiscard]] std::vector<double> state() const;
  [[nodiscard]] long steps() const;
  [[nodiscard]] long rhs_evaluations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace granular::theory::numerics
