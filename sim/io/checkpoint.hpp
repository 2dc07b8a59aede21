#pragma once
/// @file checkpoint.hpp
/// Restart files: everything needed to continue a run bit for bit, in one HDF5 file.
///
/// Layout (format "granular-checkpoint", version kCheckpointFormatVersion):
///
///     /                  +format, +format_version
///     /meta              +engine, +code_version; scene_toml, rng_state (scalar strings)
///     /state             +time, +shear_rate, +le_offset; box_length[3], x[N][3], v[N][3],
///                        omega[M][3] (M = 0 or N), image[N][3] int32, le_shift_x[K] (K = 0 or N),
///                        species[N] uint8
///     /counters          +events, +collisions, +cell_crossings, +invalid_events, +regularised,
///                        +steps, +force_evaluations (int64)
///     /restart_extra/real/<name>      float64[...]
///     /restart_extra/integer/<name>   int64[...]
///     /accumulators/<name>            float64[...]
///
/// Doubles are stored as IEEE binary64 and read back without conversion, so every value
/// (including NaN payloads, infinities and -0) round-trips exactly. Strings round-trip up to an
/// embedded NUL (scene text and RNG states contain none).
///
/// Writing is atomic: the file is written to `path + ".tmp"`, fsync'ed, then renamed over
/// `path` (POSIX rename is atomic), so an interrupted write leaves the previous checkpoint intact.
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/core/engine.hpp"
#include "sim/core/state.hpp"

namespace granular::io {

inline constexpr std::int64_t kCheckpointFormatVersion = 1;

/// Everything a restart needs.
struct CheckpointData {
  core::ParticleState state;
  core::RestartExtra extra;  ///< engine-specific named arrays
  core::EngineCounters counters;
  std::string engine;      ///< "edmd" | "dem"
  std::string scene_toml;  ///< resolved scene source
  std::string code_version;
  std::string rng_state;  ///< serialised RNG (e.g. operator<< of the engine's generator)
  std::map<std::string, std::vector<double>> accumulators;  ///< observer accumulators
};

/// A checkpoint file that cannot be read: missing file, wrong format or version, missing or
/// malformed field. The message names the file and the field.
class CheckpointError : public std::runtime_error {
 public:
  CheckpointError(const std::string& path, const std::string& field, const std::string& what)
      : std::runtime_error("checkpoint '" + path + "': field '" + field + "': " + what),
        path_(path),
        field_(field) {}
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& field() const { return field_; }

 private:
  std::string path_;
  std::string field_;
};

/// Writes `data` atomically to `path`. Throws std::invalid_argument for an inconsistent state
/// (array lengths differ, names with '/' or empty) and h5::Hdf5Error / std::filesystem errors on
/// I/O failure; in every failure case the previous file at `path` is left untouched.
void write_checkpoint(const std::string& path, const CheckpointData& data);

/// Reads a checkpoint written by write_checkpoint. Throws CheckpointError.
[[nodiscard]] CheckpointData read_checkpoint(const std::string& path);

}  // namespace granular::io
