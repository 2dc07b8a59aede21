#pragma once
/// @file walls.hpp
/// Geometry of the paper's rough walls (Sec. IV A), shared by both engines and the initial
/// states: each wall is an irregular square array of hemispherical wall particles of diameter
/// sigma_w and infinite mass, centred on the wall plane z = -Lz/2 (bottom) or +Lz/2 (top) and
/// moving with their wall along x, with a flat hard backstop at the plane so that no particle
/// can pass through a gap. Periodic in x and y. Reduced units (sigma = 1).
///
/// Layout: nx = max(1, round(Lx/a)) by ny = max(1, round(Ly/a)) sites, the spacing adjusted to
/// Lx/nx and Ly/ny so that the array is periodic; each site is displaced at random, uniformly
/// within +-jitter_xy in x and y and within [0, jitter_z] towards the interior along z (seeded:
/// the same spec gives the same walls). The paper's 25 sigma x 25 sigma face with a = sigma has
/// 625 sites per wall.
///
/// Solid fraction: the paper's phi includes the wall particles. A wall particle's hemisphere
/// inside the gap has the volume pi sigma_w^3/12 (half a sphere); wall_volume() sums it over a
/// wall, so that phi = (N pi/6 + wall_volume(bottom) + wall_volume(top)) / (Lx Ly Lz).
#include <cstdint>
#include <vector>

#include "sim/core/scene.hpp"
#include "sim/core/vec.hpp"

namespace granular::core {

/// How a wall is built (reduced units).
struct WallSpec {
  double diameter = 1.0;   ///< sigma_w
  double spacing = 1.0;    ///< a, the nominal lattice spacing
  double jitter_xy = 0.0;  ///< largest in-plane displacement of a site
  double jitter_z = 0.0;   ///< largest displacement towards the interior
  std::uint64_t seed = 1;
};

/// One wall: its sites at t = 0 (x and y in the primary cell), its plane, its speed along x.
struct Wall {
  int side = -1;            ///< -1 bottom (z = -Lz/2), +1 top (z = +Lz/2)
  double plane_z = 0.0;     ///< the backstop plane
  double velocity_x = 0.0;  ///< reduced wall speed along x
  double diameter = 1.0;    ///< sigma_w
  std::vector<Vec3> sites;  ///< wall particle centres at t = 0

  /// The centre height at which a sphere of diameter 1 touches the backstop.
  [[nodiscard]] double backstop_contact_z() const { return plane_z - side * 0.5; }
  /// Hemisphere volume inside the gap, summed over the wall (counts in phi).
  [[nodiscard]] double wall_volume() const;
};

/// Builds a wall on the side `side` of a box of edges (lx, ly, lz). Throws std::invalid_argument
/// for a non-positive size or spacing, a negative jitter, or a jitter that lets two sites of the
/// array overlap by more than their diameter (2 jitter_xy >= spacing).
[[nodiscard]] Wall make_wall(const WallSpec& spec, double lx, double ly, double lz, int side,
                             double velocity_x);

/// The two walls of a bounded scene in reduced units (sigma = 1, time core::reduced_units()),
/// bottom first; empty for the other boundaries. Seeded by the scene's seed.
[[nodiscard]] std::vector<Wall> make_walls(const Scene& scene);

/// A loaded, spring-driven top wall (Walls::top_loaded) in reduced units (mass m, length sigma,
/// time core::reduced_units): its mass, the load W (top_load, or top_load_weights N m |g|), the
/// spring constant K and the motor's speed V0. All 0 for a wall at a fixed speed.
struct LoadedWall {
  double mass = 0.0, load = 0.0, spring_constant = 0.0, motor_speed = 0.0;
};
[[nodiscard]] LoadedWall loaded_wall(const Scene& scene);

/// A loaded, spring-driven top wall's loading rate K V0 as a rate of its spring stress (the
/// spring force over the face Lx Ly, times pi/6: P* units per reduced time unit), the rate at
/// which the stress grows while the wall sticks; 0 for a wall at a fixed speed.
[[nodiscard]] double spring_stress_rate(const Scene& scene);

/// Solid fraction of a bounded box counting the wall particles' hemispheres (see Walls), for
/// n grains of diameter 1 in a box of edges L (reduced).
[[nodiscard]] double bounded_solid_fraction(std::size_t n, const std::vector<Wall>& walls,
                                            const Vec3& L);

}  // namespace granular::core
