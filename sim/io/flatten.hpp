#pragma once
/// @file flatten.hpp
/// Per-particle vectors as the row-major arrays of HDF5 datasets [N][3] (internal to sim/io).
#include <cstdint>
#include <span>
#include <vector>

#include "sim/core/vec.hpp"

namespace granular::io::detail {

/// A vector of Vec3 (Int3) seen as one array of 3N doubles (int32), without a copy: each element
/// is three packed coefficients.
inline std::span<const double> flat_view(const std::vector<core::Vec3>& v) {
  static_assert(sizeof(core::Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  return {v.empty() ? nullptr : v.front().data(), 3 * v.size()};
}
inline std::span<const std::int32_t> flat_view(const std::vector<core::Int3>& v) {
  static_assert(sizeof(core::Int3) == 3 * sizeof(std::int32_t), "Int3 must be three packed ints");
  return {v.empty() ? nullptr : v.front().data(), 3 * v.size()};
}

}  // namespace granular::io::detail
