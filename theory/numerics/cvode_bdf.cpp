#include "theory/numerics/cvode_bdf.hpp"

#include <cvode/cvode.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "theory/numerics/sundials.hpp"

namespace granular::theory::numerics {

struct CvodeBdf::Impl {
  Rhs rhs;
  long size = 0;
  SundialsContext context;
  NVectorPtr y;
  MatrixPtr matrix;
  LinearSolverPtr solver;
  void* memory = nullptr;
  double t = 0.0;
  std::exception_ptr pending;

  ~Impl() {
    if (memory != nullptr) CVodeFree(&memory);
  }

  static int rhs_trampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    return call_rhs<Impl>(t, y, ydot, user_data);
  }
};

CvodeBdf::CvodeBdf(Rhs rhs, const std::vector<double>& y0, double t0, double relative_tolerance,
                   double absolute_tolerance, int half_bandwidth, long max_steps)
    : impl_(std::make_unique<Impl>()) {
  impl_->rhs = std::move(rhs);
  impl_->size = static_cast<long>(y0.size());
  impl_->t = t0;
  impl_->y = make_serial_vector(impl_->size, impl_->context);
  double* data = N_VGetArrayPointer(impl_->y.get());
  for (std::size_t i = 0; i < y0.size(); ++i) data[i] = y0[i];

  impl_->memory = CVodeCreate(CV_BDF, impl_->context.get());
  if (impl_->memory == nullptr) throw std::runtime_error("CVodeCreate failed");
  check_sundials(CVodeInit(impl_->memory, &Impl::rhs_trampoline, t0, impl_->y.get()), "CVodeInit");
  check_sundials(CVodeSetUserData(impl_->memory, impl_.get()), "CVodeSetUserData");
  check_sundials(CVodeSStolerances(impl_->memory, relative_tolerance, absolute_tolerance),
                 "CVodeSStolerances");
  check_sundials(CVodeSetMaxNumSteps(impl_->memory, max_steps), "CVodeSetMaxNumSteps");
  const auto n = static_cast<sunindextype>(impl_->size);
  if (half_bandwidth < 0) {
    impl_->matrix.reset(SUNDenseMatrix(n, n, impl_->context.get()));
    if (!impl_->matrix) throw std::runtime_error("SUNDenseMatrix failed");
    impl_->solver.reset(SUNLinSol_Dense(impl_->y.get(), impl_->matrix.get(), impl_->context.get()));
  } else {
    impl_->matrix.reset(SUNBandMatrix(n, half_bandwidth, half_bandwidth, impl_->context.get()));
    if (!impl_->matrix) throw std::runtime_error("SUNBandMatrix failed");
    impl_->solver.reset(SUNLinSol_Band(impl_->y.get(), impl_->matrix.get(), impl_->context.get()));
  }
  if (!impl_->solver) throw std::runtime_error("SUNDIALS linear solver creation failed");
  check_sundials(CVodeSetLinearSolver(impl_->memory, impl_->solver.get(), impl_->matrix.get()),
                 "CVodeSetLinearSolver");
}

CvodeBdf::~CvodeBdf() = default;

void CvodeBdf::advance(double t_out) {
  if (t_out == impl_->t) return;
  double t_reached = impl_->t;
  const int flag = CVode(impl_->memory, t_out, impl_->y.get(), &t_reached, CV_NORMAL);
  impl_->t = t_reached;
  if (impl_->pending) {
    auto pending = impl_->pending;
    impl_->pending = nullptr;
    std::rethrow_exception(pending);
  }
  if (flag < 0) {
    char* raw_name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
    const std::string name = raw_name != nullptr ? raw_name : "?";
    std::free(raw_name);
    throw std::runtime_error("CVode failed with flag " + std::to_string(flag) + " (" + name +
                             ") at t = " + std::to_string(t_reached) + " while integrating to " +
                             std::to_string(t_out));
  }
}

std::vector<double> CvodeBdf::state() const {
  const double* data = N_VGetArrayPointer(impl_->y.get());
  return {data, data + impl_->size};
}

long CvodeBdf::steps() const {
  long n = 0;
  check_sundials(CVodeGetNumSteps(impl_->memory, &n), "CVodeGetNumSteps");
  return n;
}

long CvodeBdf::rhs_evaluations() const {
  long n = 0;
  check_sundials(CVodeGetNumRhsEvals(impl_->memory, &n), "CVodeGetNumRhsEvals");
  return n;
}

}  // namespace granular::theory::numerics
