#pragma once
/// @file state.hpp
/// The dynamic state of one run, shared by both engines and by the I/O layer.
///
/// Reduced units: length sigma, mass m, time t_u (UnitSystem::time). For sheared scenes
/// t_u = 1/gamma_dot, so times are t* and velocities are in units of sigma*gamma_dot.
/// Positions are wrapped into [-L/2, L/2) per axis; `image` counts the wraps so that
/// unwrapped x_u = x + image .* L, except that under Lees-Edwards each z wrap also moved the
/// particle by -/+ the LE offset along x: unwrapped coordinates must add that shift (the engine
/// keeps `le_shift_x`, the accumulated x shift per particle, for exactly that purpose).
#include <array>
#include <cstdint>
#include <vector>

#include "sim/core/vec.hpp"

namespace granular::core {

/// Conversion from reduced to SI units; written into every output file.
struct UnitSystem {
  double length = 1.0;  ///< [m]  (= sigma)
  double mass = 1.0;    ///< [kg] (= m)
  double time = 1.0;    ///< [s]  (= 1/gamma_dot for sheared scenes)
};

/// Periodic box with an optional Lees-Edwards shear along x with gradient z, or (bounded) a
/// box periodic in x and y between two walls at z = -+Lz/2.
struct Box {
  Vec3 length = Vec3::Ones();  ///< edge lengths (reduced)
  double shear_rate = 0.0;     ///< reduced gamma_dot (1 for sheared scenes, 0 otherwise);
                               ///< between walls the apparent rate, no Lees-Edwards images
  double le_offset = 0.0;      ///< current LE image offset along x, in [0, Lx) (0 between walls)
  bool bounded = false;        ///< walls at z = -+Lz/2, z not periodic
  double flow_offset = 0.0;    ///< wall-to-wall linear profile u_x = flow_offset + shear_rate z
                               ///< (the mean of the wall speeds; 0 for Lees-Edwards)
  /// Between walls: the x displacement of the bottom and the top wall's sites at t = 0 (reduced;
  /// at time t a wall is displaced by wall_shift_x + velocity t). 0 for a new run; a run that
  /// starts from another run's state (initial.from) carries that run's wall positions over.
  std::array<double, 2> wall_shift_x{0.0, 0.0};
  /// Lees-Edwards: the image offset at t = 0, in [0, Lx) (at time t the offset is
  /// le_offset_t0 + shear_rate Lz t, folded into [0, Lx)). 0 for a new run; a run that starts
  /// from a sheared state of another run or code (initial.from) carries its offset over.
  double le_offset_t0 = 0.0;
};

/// Synchronised particle state (all particles at `time`).
struct ParticleState {
  double time = 0.0;
  Box box;
  std::vector<Vec3> x;        ///< positions, wrapped
  std::vector<Vec3> v;        ///< velocities (lab frame)
  std::vector<Vec3> omega;    ///< spins; empty when the scene has no rotational dynamics
  std::vector<Int3> image;    ///< periodic image counters
  std::vector<double> le_shift_x;  ///< accumulated LE x shift from z wraps (unwrapping)
  std::vector<std::uint8_t> species;

  [[nodiscard]] std::size_t size() const { return x.size(); }
  /// Unwrapped position of particle i (continuous in time, LE shifts undone).
  [[nodiscard]] Vec3 unwrapped(std::size_t i) const {
    Vec3 u = x[i];
    for (int d = 0; d < 3; ++d) u[d] += image[i][d] * box.length[d];
    if (!le_shift_x.empty()) u[0] += le_shift_x[i];
    return u;
  }
};

}  // namespace granular::core
