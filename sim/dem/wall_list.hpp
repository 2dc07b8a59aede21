#pragma once
/// @file wall_list.hpp
/// Grain-wall candidate contacts of the DEM engine between rough walls (the paper's Sec. IV;
/// the wall geometry is core::Wall, shared with the event-driven engine and the initial states).
///
/// A wall is its array of wall particles (spheres of diameter sigma_w and infinite mass, centred
/// near the wall plane, moving with the wall along x) and its flat backstop, the plane itself.
/// A grain touches a wall particle at centre distance (1 + sigma_w)/2 and the backstop at 1/2.
///
/// The list holds, per grain (CSR rows like the pair list), every wall particle closer than
/// (1 + sigma_w)/2 + skin and every backstop closer than 1/2 + skin when it is built, each
/// with the periodic image of the wall particle (x and y shifts of -1, 0 or +1 box edges,
/// relative to its position wrapped into the box at the build time: WallGeometry::wrapped_x). An
/// entry is named by a code that does not depend on the image or on the wall's displacement,
///   code = 2 (s + 1) + w,   s the wall-particle index (s = -1: the backstop), w 0 bottom, 1 top,
/// and each row is sorted by code, so that the contact history is carried over a rebuild by
/// (grain, code) while the wall particles move across the periodic faces.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sim/core/walls.hpp"

namespace granular::dem {

/// Where a wall is: its displacement along x and along z from its sites' positions at t = 0.
struct WallPose {
  double x = 0.0, z = 0.0;
};

/// The two walls in reduced units (bottom first), with their motion along x.
struct WallGeometry {
  struct Side {
    int side = -1;            ///< -1 bottom, +1 top
    double plane_z = 0.0;     ///< backstop plane
    double velocity_x = 0.0;  ///< reduced wall speed
    double shift_x = 0.0;     ///< displacement at t = 0 (core::Box::wall_shift_x)
    std::vector<double> x, y, z;  ///< wall-particle centres at t = 0, x and y in [-L/2, L/2)
    /// Pose at time t of a wall moving at its fixed speed (a loaded wall's pose is the engine's).
    [[nodiscard]] WallPose pose_at(double t) const { return {shift_x + velocity_x * t, 0.0}; }
  };
  std::array<Side, 2> wall;
  double lx = 1.0, ly = 1.0;
  double site_reach = 1.0;  ///< (1 + sigma_w)/2: grain-wall-particle contact distance

  /// x of wall particle k of wall w displaced by dx, wrapped into [-lx/2, lx/2): the list's
  /// images are relative to this position at the build time.
  [[nodiscard]] double wrapped_x(std::size_t w, std::size_t k, double dx) const {
    const double px = wall[w].x[k] + dx;
    return px - lx * std::floor(px / lx + 0.5);
  }

  [[nodiscard]] static WallGeometry make(const std::vector<core::Wall>& walls, double lx,
                                         double ly, const std::array<double, 2>& shift_x);
};

/// Code of wall particle s of wall w (s = -1: the backstop), and back.
[[nodiscard]] constexpr std::int32_t wall_code(int w, std::int32_t s) { return 2 * (s + 1) + w; }
[[nodiscard]] constexpr int code_wall(std::int32_t code) { return code & 1; }
[[nodiscard]] constexpr std::int32_t code_site(std::int32_t code) { return (code >> 1) - 1; }

struct WallList {
  std::vector<std::int64_t> offsets;  ///< size n+1
  std::vector<std::int32_t> code;     ///< see wall_code()
  std::vector<std::uint8_t> image;    ///< (ix + 1) + 3 (iy + 1), the wall particle's image

  [[nodiscard]] std::size_t entries() const { return code.size(); }

  /// Builds the list for the walls at `pose` from SoA positions (x and y wrapped into the box),
  /// with cells of the wall particles in x and y.
  static WallList build(const double* x, const double* y, const double* z, std::size_t n,
                        const WallGeometry& g, const std::array<WallPose, 2>& pose, double skin);
  /// Brute-force twin (tests): every wall particle image and backstop within reach.
  static WallList reference(const double* x, const double* y, const double* z, std::size_t n,
                            const WallGeometry& g, const std::array<WallPose, 2>& pose,
                            double skin);
};

/// x and y shifts (in box edges) of image code c.
[[nodiscard]] constexpr int image_ix(std::uint8_t c) { return c % 3 - 1; }
[[nodiscard]] constexpr int image_iy(std::uint8_t c) { return c / 3 - 1; }

}  // namespace granular::dem
