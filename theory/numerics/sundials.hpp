#pragma once
/// @file sundials.hpp
/// Internal (theory/*.cpp only): RAII ownership of SUNDIALS 6.4 objects. Public theory headers
/// never include this file, so no SUNDIALS type leaks into the library interface.
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <memory>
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

/// A serial N_Vector of length n (zero-initialised); throws on allocation failure.
NVectorPtr make_serial_vector(long n, const SundialsContext& context);

}  // namespace granular::theory::numerics
