#pragma once
/// @file reference_engine.hpp
/// The slow, obviously correct twin of edmd::Engine for differential tests: every event it
/// synchronises all particles, tests all N(N-1)/2 pairs (Lees-Edwards minimum image) and
/// processes the earliest collision. No cells, no queue, no delayed states. Smooth or rough
/// spheres, constant e. O(N^2) per collision: use N <= ~200.
///
/// Bounded mode (the paper's Sec. IV): walls of wall particles at z = -+Lz/2 (core::Wall,
/// infinite mass, moving along x with their wall) with flat backstops at the wall planes, no
/// periodicity along z and no Lees-Edwards, and a uniform gravity on the free particles.
/// Pairs of free particles stay quadratic; a free particle against a wall particle or a
/// backstop feels the relative acceleration g (quartic against a wall particle, quadratic
/// against a plane). Collisions with wall particles and backstops use the wall rule
/// (wall_collision.hpp) with the wall's velocity.
#include <cstdint>
#include <vector>

#include "sim/core/state.hpp"
#include "sim/core/walls.hpp"

namespace granular::edmd {

struct ReferenceCollision {
  double t;
  std::int64_t i;
  std::int64_t j;          ///< partner particle, or -1 for a wall particle or a backstop
  int wall = -1;           ///< index of the wall (bounded mode), else -1
  std::int64_t site = -1;  ///< wall particle index, or -1 for the wall's backstop
};

/// Walls and gravity of a bounded scene (reduced units).
struct ReferenceBounds {
  std::vector<core::Wall> walls;
  core::Vec3 gravity = core::Vec3::Zero();
};

class ReferenceEngine {
 public:
  /// @param shear_rate reduced gamma_dot (0: periodic box); e constant restitution;
  /// mu, beta0, kappa rough parameters (rough when the state carries omega).
  ReferenceEngine(const core::ParticleState& s, double shear_rate, double e, double mu = 0.0,
                  double beta0 = -1.0, double kappa = 0.4);
  /// Bounded mode: positions need |z| below the backstop contact heights; x and y periodic.
  ReferenceEngine(const core::ParticleState& s, ReferenceBounds bounds, double e, double mu = 0.0,
                  double beta0 = -1.0, double kappa = 0.4);

  /// Processes the next collision and returns it (i < j).
  ReferenceCollision step();
  [[nodiscard]] const core::ParticleState& state() const { return s_; }

 private:
  ReferenceCollision step_bounded();
  /// Applies the pair rule to i and j (unit vector k from i to j, dv = v_j - v_i).
  void collide_pair(std::size_t i, std::size_t j, const core::Vec3& k, const core::Vec3& dv);

  core::ParticleState s_;
  double shear_rate_ = 0.0;
  bool bounded_ = false;
  ReferenceBounds bounds_;
  double e_, mu_, beta0_, kappa_;
};

}  // namespace granular::edmd
