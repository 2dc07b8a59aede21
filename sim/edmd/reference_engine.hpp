#pragma once
/// @file reference_engine.hpp
/// The slow, obviously correct twin of edmd::Engine for differential tests: every event it
/// synchronises all particles, tests all N(N-1)/2 pairs (Lees-Edwards minimum image) and
/// processes the earliest collision. No cells, no queue, no delayed states. Smooth or rough
/// spheres, constant e. O(N^2) per collision: use N <= ~200.
#include <cstdint>
#include <vector>

#include "sim/core/state.hpp"

namespace granular::edmd {

struct ReferenceCollision {
  double t;
  std::int64_t i;
  std::int64_t j;
};

class ReferenceEngine {
 public:
  /// @param shear_rate reduced gamma_dot (0: periodic box); e constant restitution;
  /// mu, beta0, kappa rough parameters (rough when the state carries omega).
  ReferenceEngine(const core::ParticleState& s, double shear_rate, double e, double mu = 0.0,
                  double beta0 = -1.0, double kappa = 0.4);

  /// Processes the next collision and returns it (i < j).
  ReferenceCollision step();
  [[nodiscard]] const core::ParticleState& state() const { return s_; }

 private:
  core::ParticleState s_;
  double shear_rate_;
  double e_, mu_, beta0_, kappa_;
};

}  // namespace granular::edmd
