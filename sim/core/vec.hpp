#pragma once
/// @file vec.hpp
/// Fixed-size Eigen aliases used everywhere in sim/.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace granular::core {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Int3 = Eigen::Matrix<std::int32_t, 3, 1>;

/// Axis indices, following the paper: x is the flow, y the vorticity, z the gradient.
inline constexpr int kFlow = 0;
inline constexpr int kVorticity = 1;
inline constexpr int kGradient = 2;

}  // namespace granular::core
