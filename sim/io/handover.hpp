#pragma once
/// @file handover.hpp
/// A run that starts from another run's final state (scene key `initial.from`, the path of a
/// checkpoint.h5 written by either engine, or a file of another code): the paper's "order the grains with one model, then
/// continue with another" (Sec. IV A, Figs. 16-17: smooth beads order, rough ones melt the
/// crystal; Sec. IV B: hard spheres, then DEM).
///
/// The new run starts at t = 0 with the source's positions, velocities, spins and species; only
/// the geometry must agree. Both scenes need the same particle count and diameter, the same box
/// (SI edges, relative 1e-9) and the same boundary kind; between walls the same wall particles
/// (same seed and wall keys), whose displacement at the source's last time is carried over as
/// the new run's wall shift at t = 0 (core::Box::wall_shift_x), so that no grain lands in a wall
/// particle. Everything else may change: restitution, friction, the shear rate and wall speeds,
/// the engine. Velocities and spins are converted between the two scenes' reduced units (the
/// time unit is 1/gamma_dot: a source at 4 1/s and a run at 40 1/s differ by a factor 10).
/// Spins start at 0 when the source has none; a smooth run drops them. Image counters restart
/// at 0 (displacements count from the hand-over).
///
/// A sheared Lees-Edwards source keeps its image offset: the new run's offset starts there
/// (core::Box::le_offset_t0). Not supported: a source whose top wall was loaded and
/// spring-driven (its position is the engine's state).
///
/// States of other codes (io/particle_file.hpp): an extended XYZ file (.xyz, .extxyz; its last
/// frame) or a LAMMPS data file (.data, .lmp, .lammps). The same rules hold: the particle count,
/// the box (relative 1e-6: text files round) and, when the file gives sizes, every diameter must
/// be the scene's. Units: `initial.from_units` = "reduced" (sigma and the scene's time unit,
/// unless an extended XYZ file states length_unit / time_unit as the toolkit's export does) or
/// "si" (m, s, m/s, rad/s). The cell's xz tilt (LAMMPS triclinic, extended XYZ Lattice) is the
/// Lees-Edwards offset of the images across z and becomes the run's offset at t = 0. Positions
/// are moved into the scene's box, centred on the origin (periodic images folded; between walls
/// z must lie in the gap). Types become species (extended XYZ: type as written; LAMMPS: type 1
/// is species 0); without them the scene's initial.colouring applies. Missing velocities or
/// spins start at 0. Wall particles start at their scene positions.
///
/// For the event-driven engine the state must be free of overlaps (grain pairs and grains
/// against wall particles and backstops, tolerance 1e-9 sigma), otherwise the error names the
/// pair; a DEM state handed to the event-driven engine usually overlaps and is refused.
#include <string>

#include "sim/core/scene.hpp"
#include "sim/core/state.hpp"

namespace granular::io {

/// The state the run of `target` starts from, read from the checkpoint at `path`. Throws
/// core::SceneError (key "initial.from", naming the file and the mismatch) for a source that
/// does not fit the target, io::CheckpointError for an unreadable file, core::SimulationError
/// naming the particles for an overlap.
[[nodiscard]] core::ParticleState handover_state(const core::Scene& target, const std::string& path);

}  // namespace granular::io
