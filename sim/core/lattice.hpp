#pragma once
/// @file lattice.hpp
/// FCC lattice placement shared by validation and both engines' initial states.
///
/// The box (reduced units, sigma = 1) is filled with n_x x n_y x n_z FCC unit cells
/// (4 sites each, lattice constants a_d = L_d/n_d, nearest-neighbour distance min(a_d)/sqrt 2).
/// fcc_cells() searches the cell counts near the box aspect for the largest reachable solid
/// fraction with at least N sites; a random subset of N sites is then occupied.
#include <random>
#include <vector>

#include "sim/core/scene.hpp"
#include "sim/core/vec.hpp"

namespace granular::core {

struct FccLayout {
  Int3 cells = Int3::Ones();
  double max_solid_fraction = 0.0;  ///< phi at which the nearest neighbours just touch
};

/// Best cell counts for N particles in a box of the given aspect (independent of phi).
FccLayout fcc_layout(std::int64_t n, const std::array<double, 3>& aspect);

/// Positions of a random subset of `n` sites of the layout in a box of edges L centred at 0.
/// Throws SceneError (particles.solid_fraction) when the sites would overlap.
std::vector<Vec3> fcc_positions(std::size_t n, const FccLayout& layout, const Vec3& L,
                                std::mt19937_64& rng);

}  // namespace granular::core
