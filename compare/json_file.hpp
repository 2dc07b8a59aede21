#pragma once
/// @file json_file.hpp
/// The JSON records of the validation runner and of sweeps (run records, case results, plans):
/// read back as a cache, written atomically.
#include <filesystem>
#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>

#include "sim/io/atomic_file.hpp"

namespace granular::compare {

/// The JSON document at `path`, or nothing when the file is missing or does not parse (a
/// damaged cache entry is then recomputed rather than trusted).
[[nodiscard]] inline std::optional<nlohmann::json> read_json_record(
    const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) return std::nullopt;
  try {
    return nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

/// Writes `j` (indented by one) to `path`, creating its folder; atomic as
/// io::write_text_file_atomically (a reader sees the old file or the new one, a failed write
/// throws and leaves the old file).
inline void write_json_record(const std::filesystem::path& path, const nlohmann::json& j) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  io::write_text_file_atomically(path.string(), j.dump(1) + "\n");
}

}  // namespace granular::compare
