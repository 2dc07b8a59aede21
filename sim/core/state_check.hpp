#pragma once
/// @file state_check.hpp
/// Validation of a particle state read from outside the engine (a checkpoint, a file): every
/// value finite, every particle inside the primary cell, species indices in range and, for hard
/// spheres, no pair overlapping. A state that fails is reported before an engine starts from it,
/// since the engines assume all of this and would otherwise produce wrong numbers without notice
/// (e.g. a NaN position silently changes the measured temperature).
#include <cstddef>

#include "sim/core/state.hpp"

namespace granular::core {

struct StateCheckOptions {
  /// Number of species of the scene; every species index must be smaller. Must be >= 1.
  std::size_t species_count = 1;
  /// Hard spheres (event-driven engine): no two spheres may overlap. Soft spheres (DEM) overlap
  /// by construction, so the pair check is off for them.
  bool hard_spheres = false;
  /// Sphere diameter in reduced units (sigma = 1).
  double diameter = 1.0;
  /// Largest tolerated overlap depth of two hard spheres, in units of the diameter (pair
  /// distances are rounded at every collision).
  double overlap_tolerance = 1e-9;
  /// Largest tolerated excursion of a position beyond the primary cell [-L/2, L/2), in units of
  /// the edge length along that axis (positions are extrapolated from the last event).
  double position_tolerance = 1e-9;
};

/// Throws SimulationError naming the first offending particle and its value when `s` is not a
/// valid state: per-particle arrays of different lengths; a non-finite time, shear rate, box
/// edge, LE offset, position, velocity, spin or LE shift; a non-positive box edge; an LE offset
/// outside [0, Lx]; a position outside the primary cell; a species index >= species_count; for
/// hard spheres, two spheres closer than diameter * (1 - overlap_tolerance) under the periodic
/// Lees-Edwards minimum image (the images across z = +-Lz/2 are shifted along x by le_offset).
/// The pair check uses a cell list: O(N) time and memory. Throws std::invalid_argument for
/// invalid options.
void check_state(const ParticleState& s, const StateCheckOptions& opt);

}  // namespace granular::core
