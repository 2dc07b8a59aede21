#pragma once
/// @file sundials.hpp
/// Internal (theory/*.cpp only): RAII ownership of SUNDIALS 6.4 objects. Public theory headers
/// never include this file, so no SUNDIALS type leaks into the library interface.
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <exception>
#include <memory>
#include <span>
#include <string_view>

namespace granular::theory::numerics {

/// Throws std::runtime_error naming the SUNDIALS call if flag < 0.
void check_sundials(int flag, std::string_view call);

/// Owns one SUNContext (SUNDIALS 6.x: every object is created inside a context).
class SundialsContext {
 public:
  SundialsContext();
  ~SundialsContext();
  SundialsContext(const SundialsContext&) = delete;
  SundialsContext& operator=(const SundialsContext&) = delete;
  [[nodiscard]] SUNContext get() const { return context_; }

 private:
  SUNContext context_ = nullptr;
};

struct NVectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};

using NVectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;

/// Right-hand-side callback shared by the CVODE and ERKStep wrappers. `Owner` (passed as
/// user_data) has members `rhs` (callable with t, span<const double> y, span<double> ydot),
/// `size` and `pending`. An exception from `rhs` is stored in `pending` and reported to SUNDIALS
/// as an unrecoverable failure (-1); the wrapper rethrows it after the solver call returns.
template <class Owner>
int call_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) noexcept {
  auto* self = static_cast<Owner*>(user_data);
  try {
    const auto n = static_cast<std::size_t>(self->size);
    self->rhs(t, std::span<const double>(N_VGetArrayPointer(y), n),
              std::span<double>(N_VGetArrayPointer(ydot), n));
    return 0;
  } catch (...) {
    self->pending = std::current_exception();
    return -1;
  }
}

/// A serial N_Vector of length n (zero-initialised); throws on allocation failure.
NVectorPtr make_serial_vector(long n, const SundialsContext& context);

}  // namespace granular::theory::numerics
