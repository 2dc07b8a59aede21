#pragma once
/// @file shear_band.hpp
/// Where a sheared bed starts to flow (paper Fig. 20 a): the height above a wall at which the
/// layer-averaged streaming velocity first reaches a given fraction of the velocity difference
/// across the gap. Below it lies the non-shearable (ordered) bed, above it the flowing layers.
#include <optional>
#include <span>

#include "sim/core/observables/block_averager.hpp"

namespace granular::core::observables {

struct ShearBandOnset {
  double z = 0.0;      ///< height of the crossing (same axis as the layer centres)
  double error = 0.0;  ///< from the layers' errors through the local slope
  std::size_t layer = 0;  ///< first layer at or above the threshold
};

/// Scans the profile v(z) upward from a wall at z_wall moving at v_wall, the wall itself being
/// the first point (v_wall, no error), and returns the first height at which v - v_wall reaches
/// `fraction` (v_other - v_wall), the speed difference across the gap, interpolated linearly
/// between the two points that bracket it. Its error is the interpolated velocity error over
/// the slope between them. Layer centres must be increasing and above z_wall; `fraction` in
/// (0, 1). nullopt when the profile never reaches the threshold (or is empty). Throws
/// std::invalid_argument for unequal lengths, unsorted centres or a fraction outside (0, 1).
[[nodiscard]] std::optional<ShearBandOnset> shear_band_onset(std::span<const double> z,
                                                             std::span<const Estimate> v,
                                                             double z_wall, double v_wall,
                                                             double v_other, double fraction);

}  // namespace granular::core::observables
