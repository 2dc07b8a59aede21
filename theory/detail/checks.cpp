#include "theory/detail/checks.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace granular::theory::detail {

std::string format_number(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (result.ec != std::errc()) return "?";
  return std::string(buffer, result.ptr);
}

void throw_invalid(std::string_view function, const std::string& message) {
  throw std::invalid_argument(std::string(function) + ": " + message);
}

void throw_failure(std::string_view function, const std::string& message) {
  throw std::runtime_error(std::string(function) + ": " + message);
}

void require_finite(std::string_view function, std::string_view name, double value) {
  if (!std::isfinite(value)) {
    throw_invalid(function, std::string(name) + " = " + format_number(value) + " is not finite");
  }
}

void require_open(std::string_view function, std::string_view name, double value, double lo,
                  double hi) {
  if (!(value > lo && value < hi)) {
    throw_invalid(function, std::string(name) + " = " + format_number(value) + " outside (" +
                                format_number(lo) + ", " + format_number(hi) + ")");
  }
}

void require_open_closed(std::string_view function, std::string_view name, double value, double lo,
                         double hi) {
  if (!(value > lo && value <= hi)) {
    throw_invalid(function, std::string(name) + " = " + format_number(value) + " outside (" +
                                format_number(lo) + ", " + format_number(hi) + "]");
  }
}

void require_closed_open(std::string_view function, std::string_view name, double value, double lo,
                         double hi) {
  if (!(value >= lo && value < hi)) {
    throw_invalid(function, std::string(name) + " = " + format_number(value) + " outside [" +
                                format_number(lo) + ", " + format_number(hi) + ")");
  }
}

void require_positive(std::string_view function, std::string_view name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw_invalid(function, std::string(name) + " = " + format_number(value) +
                                " must be positive and finite");
  }
}

void require_non_negative(std::string_view function, std::string_view name, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw_invalid(function, std::string(name) + " = " + format_number(value) +
                                " must be non-negative and finite");
  }
}

void require_inelastic_restitution(std::string_view function, double e) {
  if (e == 1.0) {
    throw_invalid(function,
                  "restitution e = 1: elastic spheres have no steady state in unbounded shear "
                  "(T* diverges as 1/(1 - e)); use 0 < e < 1");
  }
  require_open(function, "restitution e", e, 0.0, 1.0);
}

void require_restitution(std::string_view function, double e) {
  require_open_closed(function, "restitution e", e, 0.0, 1.0);
}

void require_solid_fraction(std::string_view function, double phi) {
  require_open(function, "solid fraction phi", phi, 0.0, 1.0);
}

void require_contact_value(std::string_view function, double chi) {
  require_positive(function, "contact value g0", chi);
}

}  // namespace granular::theory::detail
