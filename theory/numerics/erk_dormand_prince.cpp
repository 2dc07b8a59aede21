#include "theory/numerics/erk_dormand_prince.hpp"

#include <arkode/arkode_erkstep.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "theory/numerics/sundials.hpp"

namespace granular::theory::numerics {

struct ErkDormandPrince::Impl {
  Rhs rhs;
  RootFunctions roots;
  int root_count = 0;
  long size = 0;
  SundialsContext context;
  NVectorPtr y;
  void* memory = nullptr;
  double t = 0.0;
  std::exception_ptr pending;

  ~Impl() {
    if (memory != nullptr) ERKStepFree(&memory);
  }

  static int rhs_trampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    return call_rhs<Impl>(t, y, ydot, user_data);
  }

  static int root_trampoline(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    try {
      const auto n = static_cast<std::size_t>(self->size);
      self->roots(t, std::span<const double>(N_VGetArrayPointer(y), n),
                  std::span<double>(g, static_cast<std::size_t>(self->root_count)));
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
};

ErkDormandPrince::ErkDormandPrince(Rhs rhs, const std::vector<double>& y0, double t0,
                                   double relative_tolerance, double absolute_tolerance,
                                   long max_steps)
    : impl_(std::make_unique<Impl>()) {
  impl_->rhs = std::move(rhs);
  impl_->size = static_cast<long>(y0.size());
  impl_->t = t0;
  impl_->y = make_serial_vector(impl_->size, impl_->context);
  double* data = N_VGetArrayPointer(impl_->y.get());
  for (std::size_t i = 0; i < y0.size(); ++i) data[i] = y0[i];
  impl_->memory = ERKStepCreate(&Impl::rhs_trampoline, t0, impl_->y.get(), impl_->context.get());
  if (impl_->memory == nullptr) throw std::runtime_error("ERKStepCreate failed");
  check_sundials(ERKStepSetUserData(impl_->memory, impl_.get()), "ERKStepSetUserData");
  check_sundials(ERKStepSetTableNum(impl_->memory, ARKODE_DORMAND_PRINCE_7_4_5),
                 "ERKStepSetTableNum(ARKODE_DORMAND_PRINCE_7_4_5)");
  check_sundials(ERKStepSStolerances(impl_->memory, relative_tolerance, absolute_tolerance),
                 "ERKStepSStolerances");
  check_sundials(ERKStepSetMaxNumSteps(impl_->memory, max_steps), "ERKStepSetMaxNumSteps");
}

ErkDormandPrince::~ErkDormandPrince() = default;

void ErkDormandPrince::set_roots(int count, RootFunctions functions,
                                 const std::vector<int>& directions) {
  impl_->roots = std::move(functions);
  impl_->root_count = count;
  check_sundials(ERKStepRootInit(impl_->memory, count, &Impl::root_trampoline), "ERKStepRootInit");
  std::vector<int> dirs = directions;
  dirs.resize(static_cast<std::size_t>(count), 0);
  check_sundials(ERKStepSetRootDirection(impl_->memory, dirs.data()), "ERKStepSetRootDirection");
  check_sundials(ERKStepSetNoInactiveRootWarn(impl_->memory), "ERKStepSetNoInactiveRootWarn");
}

void ErkDormandPrince::set_max_step(double h_max) {
  check_sundials(ERKStepSetMaxStep(impl_->memory, h_max), "ERKStepSetMaxStep");
}

ErkDormandPrince::Advance ErkDormandPrince::advance(double t_out) {
  Advance result;
  double t_reached = impl_->t;
  const int flag = ERKStepEvolve(impl_->memory, t_out, impl_->y.get(), &t_reached, ARK_NORMAL);
  impl_->t = t_reached;
  if (impl_->pending) {
    auto pending = impl_->pending;
    impl_->pending = nullptr;
    std::rethrow_exception(pending);
  }
  if (flag < 0) {
    char* raw_name = ERKStepGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
    const std::string name = raw_name != nullptr ? raw_name : "?";
    std::free(raw_name);
    throw std::runtime_error("ERKStepEvolve failed with flag " + std::to_string(flag) + " (" +
                             name + ") at t = " + std::to_string(t_reached));
  }
  result.t = t_reached;
  if (flag == ARK_ROOT_RETURN) {
    result.root_found = true;
    result.roots.assign(static_cast<std::size_t>(impl_->root_count), 0);
    check_sundials(ERKStepGetRootInfo(impl_->memory, result.roots.data()), "ERKStepGetRootInfo");
  }
  return result;
}

std::vector<double> ErkDormandPrince::state() const {
  const double* data = N_VGetArrayPointer(impl_->y.get());
  return {data, data + impl_->size};
}

long ErkDormandPrince::steps() const {
  long n = 0;
  check_sundials(ERKStepGetNumSteps(impl_->memory, &n), "ERKStepGetNumSteps");
  return n;
}

}  // namespace granular::theory::numerics
