#pragma once
/// @file packing.hpp
/// Random initial placements shared by both engines (reduced units, sigma = 1, box centred at 0).
///
///  - random_sequential_positions(): random sequential addition (RSA). Uncorrelated, but it
///    jams near phi = 0.38 and slows long before; meant for dilute scenes.
///  - random_dense_positions(): a disordered packing up to phi ~ 0.64 by a soft-sphere quench.
///    N centres are drawn uniformly at random in the box (between walls: in the gap, at least
///    sigma/2 from each backstop) and the harmonic overlap energy
///        U = sum over overlapping pairs (d_c + eps - r)^2 / 2
///    of contacts (d_c the contact distance) grown by eps is minimised with FIRE (Bitzek et al., Phys. Rev.
///    Lett. 97, 170201, 2006). Wall particles are fixed spheres of their diameter, the backstop
///    planes fixed walls. Below the jamming density (phi_J ~ 0.64 for a fast quench, O'Hern et
///    al., Phys. Rev. E 68, 011306, 2003) a state without overlaps exists and the quench finds
///    one near its random start; it stops as soon as every pair, wall particle and backstop has
///    a clearance of at least eps/2 (the event-driven engine needs a gap).
///    A fast quench from uncorrelated points gives an amorphous packing: no lattice decides the
///    structure in advance, which is what the bounded runs of the paper (Sec. IV) need.
#include <cstdint>
#include <random>
#include <vector>

#include "sim/core/vec.hpp"
#include "sim/core/walls.hpp"

namespace granular::core {

/// The region the grain centres fill: a periodic box of edges L, or between walls (periodic in
/// x and y) when `walls` is not empty.
struct PackingRegion {
  Vec3 length = Vec3::Ones();
  const std::vector<Wall>* walls = nullptr;  ///< bottom and top wall, or null for periodic
  [[nodiscard]] bool bounded() const { return walls != nullptr && !walls->empty(); }
};

struct DensePackingOptions {
  double inflation = 2e-3;           ///< eps: contact distances grown by eps in the quench
  std::int64_t max_steps = 100000;   ///< FIRE steps before the quench gives up (phi = 0.63: ~1e4)
};

struct DensePackingReport {
  std::int64_t steps = 0;       ///< FIRE steps taken
  double min_distance = 0.0;    ///< smallest grain-grain centre distance at the end
  double min_wall_clearance = 0.0;  ///< smallest grain-wall particle or backstop clearance
};

/// Random sequential addition of n unit spheres in a periodic box of edges L (between walls the
/// caller passes the slab that keeps the centres clear of the wall particles). Throws SceneError
/// on particles.solid_fraction when it jams.
[[nodiscard]] std::vector<Vec3> random_sequential_positions(std::size_t n, const Vec3& L,
                                                            std::mt19937_64& rng);

/// The soft-sphere quench above. Throws SimulationError when no overlap-free state is found
/// within options.max_steps (phi above the jamming density), naming phi and the largest overlap.
[[nodiscard]] std::vector<Vec3> random_dense_positions(std::size_t n, const PackingRegion& region,
                                                       std::mt19937_64& rng,
                                                       const DensePackingOptions& options = {},
                                                       DensePackingReport* report = nullptr);

}  // namespace granular::core
