#pragma once
/// @file checkpoint.hpp
/// Restart files: everything needed to continue a run bit for bit, in one HDF5 file.
///
/// Layout (format "granular-checkpoint", version kCheckpointFormatVersion):
///
///     /                  +format, +format_version
///     /meta              +engine, +code_version; scene_toml, rng_state (scalar strings)
///     /state             +time, +shear_rate, +le_offset, +particle_count (= N), +bounded,
///                        +flow_offset, +wall_shift_x[2] (the last three optional on read);
///                        box_length[3], x[N][3], v[N][3],
///                        omega[M][3] (M = 0 or N), image[N][3] int32, le_shift_x[K] (K = 0 or N),
///                        species[N] uint8
///     /counters          +events, +collisions, +cell_crossings, +invalid_events, +regularised,
///                        +steps, +force_evaluations (int64)
///     /restart_extra/real           +names[K], +lengths[K]   (manifest of the K arrays)
///     /restart_extra/real/<name>      float64[...]
///     /restart_extra/integer        +names[K], +lengths[K]
///     /restart_extra/integer/<name>   int64[...]
///     /accumulators                 +names[K], +lengths[K]
///     /accumulators/<name>            float64[...]
///
/// Integrity: every dataset with elements is chunked under HDF5's Fletcher-32 filter, so flipped
/// data bytes are reported on read; the attributes and the structure live in the file's
/// metadata, which carries HDF5's own checksums (superblock version >= 2, object header version
/// 2). On read, every per-particle array must hold N = /state@particle_count entries (omega and
/// le_shift_x: N or 0), and each group of named arrays must hold exactly the arrays its manifest
/// lists, with the listed lengths (a removed, added or shortened array is an error). The values
/// themselves (finite, inside the box, no overlaps) are checked by core::check_state
/// (sim/core/state_check.hpp), which the caller runs with the engine's options. Version 1 files
/// (no checksums, manifests or particle count) are still read, with the checks that apply.
///
/// Doubles are stored as IEEE binary64 and read back without conversion, so every value
/// (including NaN payloads, infinities and -0) round-trips exactly. Strings round-trip up to an
/// embedded NUL (scene text and RNG states contain none).
///
/// Writing is atomic: HDF5 writes the file in place to `path + ".tmp"` (each array straight from
/// its owner, never the whole file in memory), every dataset is closed with its write checked,
/// then the file is fsync'ed and renamed over `path` (commit_file_atomically), so a failed or
/// interrupted write leaves the previous checkpoint intact and the temporary file removed (after
/// a kill it stays behind; remove_stale_temp_files deletes it). A failed system call (a full
/// disk) is a std::system_error naming the temporary file.
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/core/engine.hpp"
#include "sim/core/state.hpp"

namespace granular::io {

inline constexpr std::int64_t kCheckpointFormatVersion = 2;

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

/// What a checkpoint holds, by reference: write_checkpoint puts each array into the file
/// straight from its owner (the engine's synchronised state, the engine's restart sink, the
/// observers' accumulators), so writing one costs no copy of the run's data.
struct CheckpointSource {
  const core::ParticleState& state;
  /// Puts the engine-specific restart arrays (e.g. `[&](auto& s) { engine.write_restart(s); }`).
  std::function<void(core::RestartSink&)> extra;
  core::EngineCounters counters;
  std::string engine;
  std::string scene_toml;
  std::string code_version;
  std::string rng_state;
  const std::map<std::string, std::vector<double>>& accumulators;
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
/// (array lengths differ, names with '/' or empty), std::system_error naming the file and the
/// errno text on I/O failure (e.g. "write 'out/checkpoint.h5.tmp': No space left on device"),
/// h5::Hdf5Error if HDF5 cannot build the file; in every failure case the previous file at
/// `path` is left untouched and no temporary file remains.
void write_checkpoint(const std::string& path, const CheckpointData& data);
/// The same from references (see CheckpointSource); the same errors, and a name given twice
/// by the sink is a std::invalid_argument.
void write_checkpoint(const std::string& path, const CheckpointSource& source);

/// Reads a checkpoint written by write_checkpoint (format versions 1 and 2). Throws
/// CheckpointError naming the file and the field for a missing, malformed or inconsistent field
/// and for corrupted data (checksum mismatch).
[[nodiscard]] CheckpointData read_checkpoint(const std::string& path);

}  // namespace granular::io
