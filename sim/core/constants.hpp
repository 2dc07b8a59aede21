#pragma once
/// @file constants.hpp
/// The single "no event" value and numeric guards shared by the engines.
#include <limits>

namespace granular::core {

/// The one value meaning "never" for event times (+infinity).
inline constexpr double kNever = std::numeric_limits<double>::infinity();
/// pi, to double precision.
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace granular::core
