#pragma once
/// @file contact_harness.hpp
/// The DEM binary-collision harness (dem::simulate_binary_collision) as both front ends see it:
/// its options described once (name as on the command line, help, the field of the setup they
/// set, the scene key that validation errors name), the run with errors renamed to the option,
/// and the JSON and CSV outputs. `granular contact` and the Python module's granular.contact are
/// generated from this table.
#include <functional>
#include <string>
#include <vector>

#include "sim/dem/binary_collision.hpp"

namespace granular::compare {

struct ContactOption {
  enum class Kind { kNumber, kText, kFlag };
  std::string name;  ///< without the dashes: "kn", "hertz-damping"
  Kind kind = Kind::kNumber;
  std::string help;
  bool show_default = true;  ///< the CLI help shows the default value
  std::string key;           ///< the setup's validation key ("dem.kn"), "" if none
  std::function<double&(dem::BinaryCollisionSetup&)> number;
  std::function<std::string&(dem::BinaryCollisionSetup&)> text;
  std::function<bool&(dem::BinaryCollisionSetup&)> flag;
};

[[nodiscard]] const std::vector<ContactOption>& contact_options();

/// The harness's defaults (fixed steps: rtol 0).
[[nodiscard]] dem::BinaryCollisionSetup default_contact_setup();

/// Runs the collision; an invalid input is reported under its option ("option --kn = -1: ...")
/// rather than its scene key (std::invalid_argument).
[[nodiscard]] dem::BinaryCollisionResult simulate_contact(const dem::BinaryCollisionSetup& setup);

/// The JSON document of `granular contact` (inputs, contact time, restitution, the curve).
[[nodiscard]] std::string contact_json(const dem::BinaryCollisionResult& r,
                                       const dem::BinaryCollisionSetup& s, bool curve);
/// The CSV of the force-time curve with a one-line summary.
[[nodiscard]] std::string contact_csv(const dem::BinaryCollisionResult& r);

}  // namespace granular::compare
