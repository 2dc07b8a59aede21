#pragma once
/// @file particle_file.hpp
/// Particle states written by other codes, read as they are: extended XYZ (ASE, OVITO, this
/// toolkit's `granular analyze ... export`) and LAMMPS data files (`write_data`, atom styles
/// sphere and atomic). The values stay in the file's units; io/handover.hpp turns them into the
/// initial state of a run (scene key `initial.from`).
///
/// Extended XYZ (the last frame of the file is read): the comment line's Lattice="a b c" (three
/// cell vectors as rows), optional Origin (the cell's corner, default 0) and Properties. Columns
/// read: pos (required), velo (or vel, velocities), omega (or angular_velocity), radius or
/// diameter, type (integer species as written by the export); others are skipped. Optional keys
/// length_unit and time_unit ("<factor> m", "<factor> s", as the export writes them).
///
/// LAMMPS data: header counts and box ("N atoms", "xlo xhi", "ylo yhi", "zlo zhi", "xy xz yz"),
/// then the Atoms section (sphere: id type diameter density x y z [ix iy iz]; atomic: id type x y
/// z [ix iy iz]; the style from the "# style" comment or the column count) and the optional
/// Velocities section (id vx vy vz, and wx wy wz for sphere). Other sections are skipped. Image
/// flags are not used (images restart at 0).
///
/// The cell must be that of shear along x with gradient z: a = (Lx, 0, 0), b = (0, Ly, 0),
/// c = (xz, 0, Lz); xz is the Lees-Edwards offset of the images across z. Errors name the file
/// and the line.
#include <string>
#include <vector>

#include "sim/core/vec.hpp"

namespace granular::io {

struct ParticleFile {
  std::string path;
  std::string format;  ///< "extxyz" | "lammps-data"
  core::Vec3 lo = core::Vec3::Zero();      ///< the cell's lower corner
  core::Vec3 length = core::Vec3::Zero();  ///< edge lengths Lx, Ly, Lz
  double tilt_xz = 0.0;                    ///< x component of the third cell vector
  std::vector<core::Vec3> x;               ///< positions, in the file's order (LAMMPS: by id)
  std::vector<core::Vec3> v;               ///< velocities; empty when the file has none
  std::vector<core::Vec3> omega;           ///< angular velocities; empty when none
  std::vector<double> diameter;            ///< empty when the file gives no sizes
  std::vector<int> type;                   ///< species as written; empty when none
  int type_base = 0;                       ///< 0 for extended XYZ, 1 for LAMMPS (type 1 = species 0)
  std::string length_unit;                 ///< as the file states it (extended XYZ), else empty
  std::string time_unit;
};

/// "extxyz" for .xyz / .extxyz, "lammps-data" for .data / .lmp / .lammps, "checkpoint" for .h5;
/// empty otherwise.
[[nodiscard]] std::string particle_file_format(const std::string& path);

/// Reads the last frame of an extended XYZ file. Throws std::runtime_error naming the file, the
/// line and what is wrong.
[[nodiscard]] ParticleFile read_extxyz(const std::string& path);

/// Reads a LAMMPS data file. Throws std::runtime_error naming the file, the line and what is wrong.
[[nodiscard]] ParticleFile read_lammps_data(const std::string& path);

}  // namespace granular::io
