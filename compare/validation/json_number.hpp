#pragma once
/// @file json_number.hpp
/// JSON has no NaN or infinity: non-finite doubles are written as null and read back as NaN.
/// Shared by the validation cache, the report and `granular analyze`.
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

namespace granular::compare::validation {

inline nlohmann::json num(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

inline double get_num(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace granular::compare::validation
