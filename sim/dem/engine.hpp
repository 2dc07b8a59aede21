#pragma once
/// @file engine.hpp
/// Soft-sphere DEM engine. Algorithm (reduced units sigma = m = 1, time unit t_u):
///  - state: one flat buffer y = [x | v | omega | xi] in SoA blocks (x: N x's, N y's, N z's,
///    ...; xi: the tangential springs, one per neighbour pair, Mindlin only);
///  - forces: a half Verlet list (neighbour_list.hpp) with LE image codes; one loop over pairs,
///    templated on the contact model (no virtual call or model switch per pair). Threads
///    (thread_team.hpp, blocking waits): rows are split into contiguous blocks of equal pair count, one per thread; each thread
///    adds into its own force buffer and the buffers are summed in thread order, so results
///    with a fixed thread count are reproducible bit for bit;
///  - contact history (impact damping G_n, Mindlin spring, "in contact" flag) lives in arrays
///    aligned with the pair list and is carried over at each rebuild by (i, j), so it survives
///    rebuilds, wraps and LE image changes;
///  - the list is rebuilt when 2 max|d_i| + gamma_dot (1 + skin) (t - t_ref) >= skin, with d_i
///    the non-affine displacement since the last build (the affine shear part moves neighbours
///    together; the second term bounds the shear-induced relative motion of pairs within reach);
///  - integrators: velocity Verlet with rotation (forces from the half-step velocity, as LAMMPS
///    fix nve; springs advance inside the force call), or Dormand-Prince 5(4) (dopri5.hpp) with
///    history frozen within a step and updated after each accepted step;
///  - a step whose largest overlap exceeds dem.max_overlap (or non-finite motion) stops the run
///    with core::SimulationError naming the pair and suggesting a time step.
#include <cstdint>
#include <utility>
#include <vector>

#include "sim/core/engine.hpp"

namespace granular::dem {

/// What the DEM engine offers beyond core::Engine (tests, benchmarks, cluster analysis).
class DemEngine : public core::Engine {
 public:
  /// Time step (reduced); the initial step for adaptive Dormand-Prince.
  [[nodiscard]] virtual double time_step() const = 0;
  /// Pairs (i < j) in contact (overlapping) at time().
  [[nodiscard]] virtual std::vector<std::pair<std::int32_t, std::int32_t>> contacts() const = 0;
  /// Grain contacts with wall particles and backstops at time() (0 without walls).
  [[nodiscard]] virtual std::int64_t wall_contact_count() const = 0;
  /// Elastic energy stored in the normal contacts, wall contacts included (reduced), for
  /// energy checks.
  [[nodiscard]] virtual double elastic_energy() const = 0;
  /// Number of neighbour-list builds so far.
  [[nodiscard]] virtual std::int64_t list_builds() const = 0;
  /// Largest overlap at the last force evaluation (reduced, sigma = 1).
  [[nodiscard]] virtual double max_overlap() const = 0;
};

}  // namespace granular::dem
