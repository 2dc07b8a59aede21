#pragma once
/// @file frame_export.hpp
/// Particle frames as text for viewers and other codes: extended XYZ (OVITO, VMD, ASE's
/// `ase.io.read`) and the LAMMPS dump format (OVITO, VMD, LAMMPS's `read_dump`). Positions,
/// velocities and spins stay in the reduced units of the state (sigma, and the time unit of the
/// run); each frame names them. The box is the simulation box centred on the origin; a
/// Lees-Edwards offset becomes the tilt of the third cell vector (x component, folded into
/// [-Lx/2, Lx/2]); between walls z is not periodic.
#include <cstdint>
#include <ostream>
#include <string>

#include "sim/core/state.hpp"

namespace granular::io {

enum class ExportFormat { kExtxyz, kLammpsDump };

/// "extxyz" or "lammps-dump"; throws std::invalid_argument naming the allowed values.
[[nodiscard]] ExportFormat parse_export_format(const std::string& name);

struct ExportOptions {
  bool unwrapped = false;    ///< positions continuous in time (image and Lees-Edwards shifts undone)
  std::int64_t step = 0;     ///< the frame's step number (LAMMPS dump TIMESTEP)
  std::string length_unit;   ///< e.g. "0.0048 m" (written into the frame's header)
  std::string time_unit;     ///< e.g. "0.5 s"
};

/// The x component of the third cell vector: the Lees-Edwards offset folded into
/// [-Lx/2, Lx/2) (0 between walls and for unsheared boxes).
[[nodiscard]] double export_tilt(const core::Box& box);

/// Appends one frame of extended XYZ: the particle count, a comment line with
/// Lattice="Lx 0 0 0 Ly 0 tilt 0 Lz", Origin (the box's lower corner), pbc, Time and the units,
/// then per particle: species X (a placeholder element; the toolkit's species is the integer
/// `type`), pos, velo, omega (when the state has spins), radius 0.5 and type.
void write_extxyz_frame(std::ostream& out, const core::ParticleState& s, const ExportOptions& o);

/// Appends one frame of a LAMMPS dump (atom style): ITEM: TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS
/// (triclinic "xy xz yz" with the tilt when the box is sheared; "pp pp ff" between walls), and
/// ITEM: ATOMS id type x y z (xu yu zu when unwrapped) vx vy vz [omegax omegay omegaz] radius,
/// with id = index + 1 and type = species + 1.
void write_lammps_dump_frame(std::ostream& out, const core::ParticleState& s, const ExportOptions& o);

}  // namespace granular::io
