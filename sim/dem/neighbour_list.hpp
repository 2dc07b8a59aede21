#pragma once
/// @file neighbour_list.hpp
/// Half Verlet neighbour list (each pair once, i < j) built from a cell list, aware of
/// Lees-Edwards boundaries (flow x, gradient z, vorticity y). Pairs are stored in CSR form
/// (row i = the partners j > i of particle i, sorted by j) with an image code: the partner's
/// image is x_j + ix Lx + iz d, y_j + iy Ly, z_j + iz Lz (d the LE offset), moving with
/// v_x + iz gamma_dot Lz, where code = (ix+1) + 3(iy+1) + 9(iz+1).
///
/// The list holds every image pair closer than r_list = sigma + skin when it is built.
/// Positions are wrapped into the box only at a rebuild; in between, the stored image codes stay
/// valid, and with the LE offset d(t) = d_ref + gamma_dot Lz (t - t_ref) kept unwrapped the pair
/// vectors are continuous in time. NeighbourList::reference() is the brute-force twin.
#include <array>
#include <cstdint>
#include <vector>

namespace granular::dem {

/// The periodic, possibly sheared, box in reduced units.
struct LeBox {
  std::array<double, 3> length = {1.0, 1.0, 1.0};
  double shear_rate = 0.0;  ///< reduced gamma_dot (0: plain periodic)
  double offset = 0.0;      ///< current LE offset d (unwrapped between rebuilds)
};

/// Shift of each of the 27 image codes for the current offset.
struct ImageShifts {
  std::array<double, 27> x{}, y{}, z{}, vx{};
  static ImageShifts make(const LeBox& box);
};

/// Image code of the image of j nearest to i (LE minimum image), given the pair vector
/// r = x_j - x_i in the primary cell; the caller adds the shifts of that code.
[[nodiscard]] int minimum_image_code(double dx, double dy, double dz, const LeBox& box);

struct NeighbourList {
  std::vector<std::int64_t> offsets;  ///< size n+1; row i is [offsets[i], offsets[i+1])
  std::vector<std::int32_t> partner;  ///< j for each pair
  std::vector<std::uint8_t> image;    ///< image code for each pair
  double r_list = 0.0;

  [[nodiscard]] std::size_t pairs() const { return partner.size(); }
  [[nodiscard]] std::size_t rows() const { return offsets.empty() ? 0 : offsets.size() - 1; }

  /// Builds the list with a cell list (cells >= r_list; at least 3 per axis, else all pairs).
  /// Positions must be wrapped into [-L/2, L/2) and box.offset into [-Lx/2, Lx/2), so that
  /// every pair needs an x image in {-1, 0, 1}. SoA inputs.
  static NeighbourList build(const double* x, const double* y, const double* z, std::size_t n,
                             const LeBox& box, double r_list);
  /// O(n^2) twin for tests: every pair whose minimum-image distance is < r_list.
  static NeighbourList reference(const double* x, const double* y, const double* z,
                                 std::size_t n, const LeBox& box, double r_list);
};

/// Throws core::SceneError unless every box edge exceeds 2 r_list (one image per pair).
void check_box(const LeBox& box, double r_list);

}  // namespace granular::dem
