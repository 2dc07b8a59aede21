#pragma once
/// @file observer.hpp
/// Observers receive events (EDMD collisions), steps (DEM) and periodic samples from an engine.
/// Writers are observers too; no engine code knows HDF5.
#include <cstdint>
#include <string>

#include "sim/core/state.hpp"
#include "sim/core/vec.hpp"

namespace granular::core {

/// One binary collision (EDMD) as seen by observers. Reduced units.
struct CollisionRecord {
  double t = 0.0;
  std::int64_t i = -1;
  std::int64_t j = -1;        ///< partner, or -1 for a wall
  Vec3 r_ij = Vec3::Zero();   ///< x_j - x_i at contact (minimum image)
  Vec3 impulse = Vec3::Zero();///< momentum transferred to j (-impulse to i)
  double energy_loss = 0.0;   ///< kinetic energy lost (>= 0)
  double normal_speed = 0.0;  ///< |k . V| before impact
  bool regularised = false;   ///< collapse guard made it elastic
  int wall = -1;              ///< against a wall (j = -1): 0 bottom, 1 top; r_ij then points to
                              ///< the wall particle (or the backstop's contact point) and
                              ///< `impulse` is the momentum delivered to the wall
  Vec3 wall_velocity = Vec3::Zero();  ///< that wall's velocity (energy loss is in its frame)
};

/// The momentum that lasting grain contacts deliver to a wall over one DEM step (the event-driven
/// engine reports wall collisions as CollisionRecords instead). Reduced units.
struct WallImpulse {
  double t = 0.0;                     ///< end of the step
  int wall = 0;                       ///< 0 bottom, 1 top
  Vec3 impulse = Vec3::Zero();        ///< contact force on the wall times the step
  Vec3 wall_velocity = Vec3::Zero();  ///< that wall's velocity
  std::int64_t new_contacts = 0;      ///< grain contacts with that wall that began in the step
  double dt = 0.0;                    ///< the step
  Vec3 position = Vec3::Zero();       ///< the wall's displacement (x, 0, z) at t
  bool driven = false;                ///< a loaded, spring-driven wall
  double spring_force = 0.0;          ///< its spring's force along x at t (driven only)
};

/// What the engine passes at each sample: a synchronised state plus run counters.
struct Sample {
  const ParticleState& state;
  std::int64_t events = 0;
  std::int64_t collisions = 0;
  bool production = false;  ///< false during equilibration
};

class Observer {
 public:
  virtual ~Observer() = default;
  /// Called for each collision (EDMD only). Keep it cheap: it is on the hot path.
  virtual void on_collision(const CollisionRecord& /*c*/) {}
  /// Called once per wall after each DEM step between walls.
  virtual void on_wall_impulse(const WallImpulse& /*w*/) {}
  /// Called at the scene's sample interval with a synchronised state.
  virtual void on_sample(const Sample& /*s*/) {}
  /// Called once at the end (or on SIGINT) with the final state.
  virtual void on_finish(const Sample& /*s*/) {}
};

}  // namespace granular::core
