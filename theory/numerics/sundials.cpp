#include "theory/numerics/sundials.hpp"

#include <stdexcept>
#include <string>

namespace granular::theory::numerics {

void check_sundials(int flag, std::string_view call) {
  if (flag < 0) {
    throw std::runtime_error("SUNDIALS call " + std::string(call) + " failed with flag " +
                             std::to_string(flag));
  }
}

SundialsContext::SundialsContext() {
  check_sundials(SUNContext_Create(nullptr, &context_), "SUNContext_Create");
}

SundialsContext::~SundialsContext() {
  if (context_ != nullptr) SUNContext_Free(&context_);
}

NVectorPtr make_serial_vector(long n, const SundialsContext& context) {
  NVectorPtr v(N_VNew_Serial(static_cast<sunindextype>(n), context.get()));
  if (!v) throw std::runtime_error("N_VNew_Serial failed (length " + std::to_string(n) + ")");
  N_VConst(0.0, v.get());
  return v;
}

}  // namespace granular::theory::numerics
