#pragma once
/// @file layer_grid.hpp
/// Equal-width layers along the gradient axis z, shared by profiles, PDFs and mixing.
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>

#include "sim/core/state.hpp"
#include "sim/core/vec.hpp"

namespace granular::core::observables {

/// `count` layers of equal width covering [z_lo, z_hi). When `periodic`, the grid is one full
/// period of a periodic z axis (z_hi - z_lo = Lz) and coordinates are folded into it.
struct LayerGrid {
  double z_lo = -0.5;
  double z_hi = 0.5;
  std::size_t count = 1;
  bool periodic = false;

  /// The whole box [-Lz/2, Lz/2) in `count` layers: periodic (Lees-Edwards / periodic
  /// scenes), or between walls from one wall plane to the other, not periodic.
  [[nodiscard]] static LayerGrid from_box(const Box& box, std::size_t count) {
    const double lz = box.length[kGradient];
    return LayerGrid{-0.5 * lz, 0.5 * lz, count, !box.bounded};
  }

  [[nodiscard]] double span() const { return z_hi - z_lo; }
  [[nodiscard]] double width() const { return span() / static_cast<double>(count); }
  [[nodiscard]] double centre(std::size_t l) const {
    return z_lo + (static_cast<double>(l) + 0.5) * width();
  }
  /// Throws std::invalid_argument when the grid is empty or inverted.
  void check() const {
    if (count == 0 || !(z_hi > z_lo)) {
      throw std::invalid_argument("LayerGrid: need count >= 1 and z_hi > z_lo");
    }
  }
  /// Layer containing z (folded into the period when periodic), or nullopt outside the grid.
  [[nodiscard]] std::optional<std::size_t> index(double z) const {
    double u = (z - z_lo) / width();
    if (periodic) {
      const double n = static_cast<double>(count);
      u -= n * std::floor(u / n);
    }
    if (!(u >= 0.0)) return std::nullopt;
    auto l = static_cast<std::size_t>(u);
    if (periodic && l == count) l = 0;  // u rounded up to exactly count
    if (l >= count) return std::nullopt;
    return l;
  }
};

}  // namespace granular::core::observables
