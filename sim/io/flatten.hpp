#pragma once
/// @file flatten.hpp
/// Row-major flattening of per-particle vectors for HDF5 datasets [N][3] (internal to sim/io).
#include <cstdint>
#include <span>
#include <vector>

#include "sim/core/vec.hpp"

namespace granular::io::detail {

inline std::vector<double> flatten(const std::vector<core::Vec3>& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int d = 0; d < 3; ++d) out[3 * i + static_cast<std::size_t>(d)] = v[i][d];
  return out;
}

inline std::vector<std::int32_t> flatten(const std::vector<core::Int3>& v) {
  std::vector<std::int32_t> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int d = 0; d < 3; ++d) out[3 * i + static_cast<std::size_t>(d)] = v[i][d];
  return out;
}

/// The same rows without a copy: a vector of Vec3 (Int3) is one array of 3N doubles (int32),
/// since each element is three packed coefficients.
inline std::span<const double> flat_view(const std::vector<core::Vec3>& v) {
  static_assert(sizeof(core::Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  return {v.empty() ? nullptr : v.front().data(), 3 * v.size()};
}
inline std::span<const std::int32_t> flat_view(const std::vector<core::Int3>& v) {
  static_assert(sizeof(core::Int3) == 3 * sizeof(std::int32_t), "Int3 must be three packed ints");
  return {v.empty() ? nullptr : v.front().data(), 3 * v.size()};
}

}  // namespace granular::io::detail
