#pragma once
/// @file checks.hpp
/// Internal (theory/*.cpp only): argument checks that throw std::invalid_argument with the
/// function name, the argument name, its value and the allowed range. No value is ever returned
/// silently outside a formula's validity range.
#include <string>
#include <string_view>

namespace granular::theory::detail {

/// Shortest round-trip text of a double (for messages).
std::string format_number(double value);

/// Throws std::invalid_argument("<function>: <message>").
[[noreturn]] void throw_invalid(std::string_view function, const std::string& message);

/// Throws std::runtime_error("<function>: <message>") (solver failures).
[[noreturn]] void throw_failure(std::string_view function, const std::string& message);

/// Requires a finite value.
void require_finite(std::string_view function, std::string_view name, double value);

/// Requires lo < value < hi (open interval).
void require_open(std::string_view function, std::string_view name, double value, double lo,
                  double hi);

/// Requires lo < value <= hi.
void require_open_closed(std::string_view function, std::string_view name, double value, double lo,
                         double hi);

/// Requires lo <= value < hi.
void require_closed_open(std::string_view function, std::string_view name, double value, double lo,
                         double hi);

/// Requires value > 0 (and finite).
void require_positive(std::string_view function, std::string_view name, double value);

/// Requires value >= 0 (and finite).
void require_non_negative(std::string_view function, std::string_view name, double value);

/// Normal restitution for a steady state: 0 < e < 1 (e = 1 has no steady sheared state).
void require_inelastic_restitution(std::string_view function, double e);

/// Normal restitution where the elastic limit is allowed: 0 < e <= 1.
void require_restitution(std::string_view function, double e);

/// Solid fraction of a fluid state: 0 < phi < 1 (a closure's tighter bound is checked by g0).
void require_solid_fraction(std::string_view function, double phi);

/// Pair distribution at contact: chi >= 1 is not required (g_c of the seed is < 1 nowhere, but a
/// user value may be anything positive), only chi > 0 and finite.
void require_contact_value(std::string_view function, double chi);

}  // namespace granular::theory::detail
