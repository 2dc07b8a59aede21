#pragma once
/// @file error.hpp
/// Exception types carrying context. No error codes, no globals.
#include <sstream>
#include <stdexcept>
#include <string>

namespace granular::core {

/// Invalid scene input: the message names the key, the value and the allowed range.
class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& key, const std::string& value, const std::string& allowed)
      : std::runtime_error("scene key '" + key + "' = " + value + ": " + allowed), key_(key) {}
  [[nodiscard]] const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/// A value as written in error messages (10 significant digits).
inline std::string format_value(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

/// Throws SceneError(key, value, allowed) unless `ok`.
inline void require_scene(bool ok, const std::string& key, double value,
                          const std::string& allowed) {
  if (!ok) throw SceneError(key, format_value(value), allowed);
}

/// A simulation that cannot continue (e.g. inelastic collapse, time step too large).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace granular::core
