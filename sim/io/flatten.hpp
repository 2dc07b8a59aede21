#pragma once
/// @file flatten.hpp
/// Row-major flattening of per-particle vectors for HDF5 datasets [N][3] (internal to sim/io).
#include <cstdint>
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

}  // namespace granular::io::detail
