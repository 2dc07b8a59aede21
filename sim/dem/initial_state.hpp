#pragma once
/// @file initial_state.hpp
/// The DEM engine's initial state from a Scene, in reduced units (length sigma, mass m, time
/// core::reduced_units(scene).time).
///  - Placement kFccMelt: a random subset of N of the M = 4 n_x n_y n_z sites of an FCC lattice
///    filling the box (cells per axis as in core::validate, so the nearest-neighbour distance is
///    >= sigma and nothing overlaps). There is no separate melt stage: the shear melts the
///    lattice (the DEM engine ignores initial.melt_collisions_per_particle).
///  - Placement kRandom: random sequential addition without overlap (core::packing).
///  - Placement kRandomDense: the soft-sphere quench of core::random_dense_positions.
///  - Velocities kPaperShear (paper Sec. III): v_x = gamma_dot z + noise gamma_dot Lz U(-1/2,1/2)
///    with the mean of the random part removed, v_y = v_z = 0, zero spins. kMaxwell: Gaussian
///    with <c_a^2> = theta0 per component around the shear profile, zero mean peculiar momentum.
///  - Colouring kHalves: species 0 for z > 0, species 1 below; kSingle: all species 0.
#include <cstdint>

#include "sim/core/scene.hpp"
#include "sim/core/state.hpp"

namespace granular::dem {

/// Throws core::SceneError when the placement cannot be done (e.g. RSA jammed).
[[nodiscard]] core::ParticleState initial_state(const core::Scene& scene, std::uint64_t seed);

}  // namespace granular::dem
