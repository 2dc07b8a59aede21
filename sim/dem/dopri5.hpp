#pragma once
/// @file dopri5.hpp
/// Embedded Dormand-Prince 5(4) (Dormand & Prince 1980, J. Comput. Appl. Math. 6, 19; the
/// paper's integrator, Sec. II B) through SUNDIALS ARKODE ERKStep (6.4 API, table
/// ARKODE_DORMAND_PRINCE_7_4_5), with fixed steps (ERKStepSetFixedStep) or adaptive steps
/// (ERKStepSStolerances). No SUNDIALS type appears in this header.
///
/// The caller owns the state buffer y; the integrator wraps it (no copy) and writes the
/// solution back into it after each step. Contact history is frozen during a step: after a step
/// the caller may change y or the right-hand side (new or ended contacts, spring projection) and
/// must then call reset(), which discards ARKODE's cached f(t_n, y_n) but keeps the step size.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

namespace granular::dem {

class Dopri5 {
 public:
  /// dy/dt = f(t, y); ydot has the same length as y.
  using Rhs = std::function<void(double t, const double* y, double* ydot)>;

  /// @param fixed_step > 0: fixed steps of this size; otherwise adaptive with rtol, atol
  ///        (initial step `initial_step` when > 0).
  Dopri5(std::size_t n, double* y, double t0, Rhs rhs, double fixed_step, double rtol,
         double atol, double initial_step = 0.0);
  ~Dopri5();
  Dopri5(const Dopri5&) = delete;
  Dopri5& operator=(const Dopri5&) = delete;

  /// Takes one step, never past t_stop; y then holds the solution. Returns the new time.
  /// Throws core::SimulationError when ARKODE fails (with its flag name).
  double step(double t_stop);
  /// The state was changed from outside at time t (same buffer, same length).
  void reset(double t);
  /// The state buffer was reallocated or changed length (e.g. a neighbour-list rebuild).
  void resize(std::size_t n, double* y, double t);

  [[nodiscard]] double time() const { return t_; }
  [[nodiscard]] double last_step() const;
  [[nodiscard]] std::int64_t steps() const { return steps_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double t_ = 0.0;
  std::int64_t steps_ = 0;
};

}  // namespace granular::dem
