#include "sim/dem/dopri5.hpp"

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <string>

#include "sim/core/error.hpp"

namespace granular::dem {

struct Dopri5::Impl {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  void* mem = nullptr;
  Rhs rhs;
  double fixed_step = 0.0;

  static int f(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    self->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    return 0;
  }
  void check(int flag, const char* what) const {
    if (flag < 0)
      throw core::SimulationError(std::string("ARKODE ") + what + " failed: " +
                                  ERKStepGetReturnFlagName(flag));
  }
  ~Impl() {
    if (mem != nullptr) ERKStepFree(&mem);
    if (y != nullptr) N_VDestroy(y);
    if (ctx != nullptr) SUNContext_Free(&ctx);
  }
};

Dopri5::Dopri5(std::size_t n, double* y, double t0, Rhs rhs, double fixed_step, double rtol,
               double atol, double initial_step)
    : impl_(std::make_unique<Impl>()), t_(t0) {
  auto& m = *impl_;
  m.rhs = std::move(rhs);
  m.fixed_step = fixed_step;
  m.check(SUNContext_Create(nullptr, &m.ctx), "SUNContext_Create");
  m.y = N_VMake_Serial(static_cast<sunindextype>(n), y, m.ctx);
  m.mem = ERKStepCreate(&Impl::f, t0, m.y, m.ctx);
  if (m.mem == nullptr) throw core::SimulationError("ARKODE ERKStepCreate failed");
  m.check(ERKStepSetUserData(m.mem, &m), "ERKStepSetUserData");
  m.check(ERKStepSetTableNum(m.mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum");
  m.check(ERKStepSetMaxNumSteps(m.mem, -1), "ERKStepSetMaxNumSteps");  // no limit
  m.check(ERKStepSetMaxHnilWarns(m.mem, -1), "ERKStepSetMaxHnilWarns");
  if (fixed_step > 0.0) {
    m.check(ERKStepSetFixedStep(m.mem, fixed_step), "ERKStepSetFixedStep");
  } else {
    m.check(ERKStepSStolerances(m.mem, rtol, atol), "ERKStepSStolerances");
    if (initial_step > 0.0) m.check(ERKStepSetInitStep(m.mem, initial_step), "ERKStepSetInitStep");
  }
}

Dopri5::~Dopri5() = default;

double Dopri5::step(double t_stop) {
  auto& m = *impl_;
  m.check(ERKStepSetStopTime(m.mem, t_stop), "ERKStepSetStopTime");
  sunrealtype t = t_;
  m.check(ERKStepEvolve(m.mem, t_stop, m.y, &t, ARK_ONE_STEP), "ERKStepEvolve");
  t_ = t;
  ++steps_;
  return t_;
}

void Dopri5::reset(double t) {
  auto& m = *impl_;
  m.check(ERKStepReset(m.mem, t, m.y), "ERKStepReset");
  t_ = t;
}

void Dopri5::resize(std::size_t n, double* y, double t) {
  auto& m = *impl_;
  N_Vector fresh = N_VMake_Serial(static_cast<sunindextype>(n), y, m.ctx);
  m.check(ERKStepResize(m.mem, fresh, 1.0, t, nullptr, nullptr), "ERKStepResize");
  N_VDestroy(m.y);
  m.y = fresh;
  t_ = t;
}

double Dopri5::last_step() const {
  sunrealtype h = 0.0;
  ERKStepGetLastStep(impl_->mem, &h);
  return h;
}

}  // namespace granular::dem
