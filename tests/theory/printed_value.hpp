#pragma once
/// @file printed_value.hpp
/// "Agrees to the digits printed": |computed - printed| <= half a unit of the last printed digit,
/// plus 1e-9 relative slack (quadrature and Newton convergence of the computation, measured at
/// < 1e-10). Semantics: absolute, derived from the text of the printed number.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <string_view>

namespace granular::theory::test_support {

inline double parse(std::string_view text) { return std::stod(std::string(text)); }

/// Half a unit in the last printed place ("0.0902" -> 5e-5, "991" -> 0.5).
inline double half_unit_last_digit(std::string_view text) {
  const auto dot = text.find('.');
  if (dot == std::string_view::npos) return 0.5;
  const auto decimals = static_cast<int>(text.size() - dot - 1);
  return 0.5 * std::pow(10.0, -decimals);
}

inline ::testing::AssertionResult matches_printed(double computed, std::string_view printed) {
  const double value = parse(printed);
  const double allowed = half_unit_last_digit(printed) + 1e-9 * std::abs(value);
  if (std::abs(computed - value) <= allowed) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "computed " << computed << " does not round to printed "
                                       << printed << " (allowed deviation " << allowed << ")";
}

}  // namespace granular::theory::test_support
