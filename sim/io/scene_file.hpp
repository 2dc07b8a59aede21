#pragma once
/// @file scene_file.hpp
/// The only scene-file parser (TOML, schema version 1). Dimensional values carry explicit units
/// as strings ("4.8 mm", "2 1/s"); a bare number for a dimensional key is an error, and so is an
/// unknown key. See data/scenes/README.md for the reference of every key.
#include <string>
#include <utility>
#include <vector>

#include "sim/core/scene.hpp"

namespace granular::io {

/// One `--set key=value` override: dotted key (e.g. "particles.solid_fraction") and a TOML value
/// text ("0.3", "\"0.5 m/s\"", "[1,1,2]"); a value that is not valid TOML is taken as a string.
using Override = std::pair<std::string, std::string>;

/// Parses "key=value" as given on the command line.
Override parse_override(const std::string& text);

/// Reads, overrides, converts and validates a scene. Throws core::SceneError (naming the key,
/// the value and the allowed range) or std::runtime_error (file or TOML syntax) on bad input.
core::Scene load_scene(const std::string& path, const std::vector<Override>& overrides = {});

/// The same from TOML text (tests, restarts: a checkpoint stores the resolved scene text).
core::Scene parse_scene(const std::string& toml_text, const std::vector<Override>& overrides = {},
                        const std::string& origin = "<string>");

/// Converts "<number> <unit>" to SI for the given dimension name (length, time, mass, density,
/// rate, velocity, acceleration, specific_energy, stiffness, damping, hertz_stiffness, force).
double parse_quantity(const std::string& key, const std::string& text, const std::string& dimension);

}  // namespace granular::io
