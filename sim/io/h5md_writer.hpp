#pragma once
/// @file h5md_writer.hpp
/// Trajectory and observable output in the H5MD 1.1 layout (de Buyl, Colberg & Hoefling,
/// Comp. Phys. Comm. 185, 1546 (2014); https://www.nongnu.org/h5md/), readable by h5py,
/// pyh5md, VMD's h5md plugin and MDAnalysis.
///
/// File layout (all values in reduced units: length sigma, mass m, time t_u). /parameters/units
/// gives the SI size of each reduced unit; the particle group carries no `unit` attributes
/// (optional in H5MD), so that MDAnalysis reads it with convert_units=False; the observables
/// carry H5MD unit strings of scaled SI units (e.g. "0.5 s"):
///
///     /h5md                       +version = [1, 1]
///          author                 +name
///          creator                +name = "granular", +version = <code version>
///          modules/units          +version = [1, 0], +system = "SI"
///     /parameters                 +engine, +code_version, +seed (uint64), +particle_group,
///                                 +schema = "granular-h5md", +schema_version,
///                                 +contents ("particles", "observables" or both)
///          scene_toml             scalar string: the resolved scene source
///          units                  +length_m, +mass_kg, +time_s (size of the reduced units),
///                                 +description
///     /particles/<group>          (group name from the constructor, "all" by default)
///          position               {step, time, value[F][N][3]}  wrapped, in [-L/2, L/2)
///          velocity               {step, time, value[F][N][3]}  lab frame
///          image                  {step, time, value[F][N][3]}  int32 periodic image counters
///          species                {step, time, value[F][N]}     uint8 species id
///          spin                   {step, time, value[F][N][3]}  angular velocity (only when the
///                                                               state carries omega)
///                                                               [non-standard]
///          le_shift_x             {step, time, value[F][N]}     accumulated Lees-Edwards x shift
///                                                               (only when the state carries
///                                                               it) [non-standard]
///          box                    +dimension = 3, +boundary = ["periodic" x 3],
///                                 +shear_rate (reduced gamma_dot) [non-standard]
///               edges             {step, time, value[F][3][3]}  rows: the cell's edge vectors,
///                                                               the third (tilt, 0, Lz) with the
///                                                               Lees-Edwards offset folded into
///                                                               [-Lx/2, Lx/2) as tilt
///               lees_edwards_offset {step, time, value[F]}  [non-standard]
///     /observables/<name>         {step, time, value[K][...]}  (in the second file when
///                                 H5mdOptions::observables_path is given)
///
/// `step` and `time` of every per-frame element are hard links to those of `position`, as the
/// H5MD specification requires for `image` and `box`. The trajectory `step` is the frame index
/// (0, 1, 2, ...): event-driven dynamics has no integration step, and the engines' event counters
/// restart at production. Observable steps are whatever the caller passes.
///
/// Non-standard elements. Under Lees-Edwards boundaries the H5MD rule R = r + L*image does not
/// give the unwrapped position: each crossing of z = +-Lz/2 also moved the particle along x by
/// the image offset. The unwrapped position is R = r + L*image + (le_shift_x, 0, 0)
/// (see core::ParticleState::unwrapped). `box/lees_edwards_offset` is core::Box::le_offset at
/// that frame (the x shift of the periodic images across z = +-Lz/2, in [0, Lx));
/// `box@shear_rate` is core::Box::shear_rate (reduced gamma_dot) of the first frame. Each
/// non-standard item also carries a `description` attribute in the file. Readers that do not know
/// these names ignore them.
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "sim/core/observer.hpp"
#include "sim/core/state.hpp"
#include "sim/core/vec.hpp"
#include "sim/io/hdf5.hpp"

namespace granular::io {

/// Version of the granular-specific parts of the H5MD file (/parameters and the non-standard
/// elements). Readers check /parameters@schema_version. 2: the particle group without unit
/// attributes (reduced units, /parameters/units) and box/edges as a 3 x 3 matrix with the
/// Lees-Edwards tilt, and `granular run` writes /observables to observables.h5 (1: edges as the 3
/// edge lengths, scaled SI unit strings, observables in the trajectory file).
inline constexpr std::int64_t kH5mdSchemaVersion = 2;

/// Run metadata written once into /h5md and /parameters.
struct H5mdHeader {
  std::string scene_toml;    ///< resolved scene source text
  std::string code_version;  ///< e.g. git describe
  std::string engine;        ///< "edmd" | "dem"
  core::UnitSystem units;    ///< SI size of the reduced units
  std::uint64_t seed = 0;
  std::string author = "unknown";  ///< /h5md/author@name (H5MD requires one)
};

struct H5mdOptions {
  int deflate = 0;  ///< gzip level 1..9 for the per-particle datasets; 0 = uncompressed
  /// When given, /observables goes to this second H5MD file (same /h5md and /parameters) and the
  /// trajectory file holds /particles only. MDAnalysis's H5MD reader reads every member of
  /// /observables at the particle frame index, so a trajectory file whose observables are time
  /// series on their own grid, or nested groups, does not open there; `granular run` therefore
  /// writes trajectory.h5 and observables.h5.
  std::string observables_path;
};

/// Observer that writes an H5MD file. The run driver calls write_frame at the snapshot interval
/// and write_observable for time series; on_finish writes the final frame (unless a frame at the
/// same time was just written) and flushes; close() then releases the file and reports any
/// failure. The destructor closes too but cannot report, so callers that need to know the file
/// is complete call close().
///
/// Write failures (disk full, I/O error) throw h5::Hdf5Error naming the file and the errno text.
/// From then on the file is incomplete: every later write throws as well, so a truncated file is
/// never reported as written, and the writer can still be destroyed (or closed) without a crash.
class H5mdWriter : public core::Observer {
 public:
  /// Creates (truncates) `path` and writes the metadata. Throws h5::Hdf5Error on I/O failure.
  H5mdWriter(const std::string& path, const H5mdHeader& header,
             const std::string& particle_group = "all", const H5mdOptions& options = {});
  H5mdWriter(const H5mdWriter&) = delete;
  H5mdWriter& operator=(const H5mdWriter&) = delete;
  H5mdWriter(H5mdWriter&&) = delete;
  H5mdWriter& operator=(H5mdWriter&&) = delete;
  ~H5mdWriter() override;

  /// Appends one trajectory frame. The particle count, and the presence of omega and of
  /// le_shift_x, must stay those of the first frame (std::invalid_argument otherwise); frame
  /// times must not decrease. Flushes the file afterwards, so a crashed run keeps its frames.
  void write_frame(const core::Sample& sample);

  /// Appends a scalar to /observables/<name> (name may contain '/' for subgroups).
  void write_observable(const std::string& name, std::int64_t step, double time, double value);
  /// Appends a vector sample, stored as value[K][3].
  void write_observable(const std::string& name, std::int64_t step, double time,
                        const core::Vec3& value);
  /// Appends a matrix sample, stored row-major as value[K][3][3] (value[k][i][j] = M(i, j)).
  void write_observable(const std::string& name, std::int64_t step, double time,
                        const core::Mat3& value);
  /// General tensor sample: `values` in C order with the given shape (the shape of the first
  /// sample fixes the element; later samples must match, else std::invalid_argument).
  void write_observable(const std::string& name, std::int64_t step, double time,
                        std::span<const double> values, const std::vector<std::uint64_t>& shape);
  /// Sets the H5MD `unit` attribute of an observable's value dataset (e.g. "kg s-2"). Must be
  /// called after the observable's first sample.
  void set_observable_unit(const std::string& name, const std::string& unit);

  /// Writes the final frame (skipped when the last frame has the same time) and flushes.
  void on_finish(const core::Sample& sample) override;

  /// Flushes HDF5 buffers to the operating system.
  void flush();
  /// Flushes and closes the file (all datasets and groups). Throws h5::Hdf5Error if anything
  /// written so far did not reach the file; every identifier is released either way. Later
  /// writes throw std::logic_error. Idempotent.
  void close();

  [[nodiscard]] std::int64_t frames_written() const { return frames_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  struct Element {
    h5::Group group;
    h5::Dataset step;
    h5::Dataset time;
    h5::Dataset value;
    std::vector<std::uint64_t> shape;  ///< shape of one sample
    std::int64_t last_step = 0;
    double last_time = 0.0;
    std::int64_t samples = 0;
  };

  void create_trajectory(const core::ParticleState& state);
  void require_open() const;
  Element& observable(const std::string& name, const std::vector<std::uint64_t>& shape);

  std::string path_;
  core::UnitSystem units_;
  std::string group_name_;
  H5mdOptions options_;
  h5::File file_;  // declared before the datasets: destroyed (closed) after them
  h5::File observables_file_;  // invalid unless options_.observables_path is given
  h5::Group particles_;
  h5::Group observables_;
  bool trajectory_created_ = false;
  std::size_t n_ = 0;
  bool has_spin_ = false;
  bool has_le_shift_ = false;
  h5::Dataset step_;
  h5::Dataset time_;
  h5::Dataset position_;
  h5::Dataset velocity_;
  h5::Dataset image_;
  h5::Dataset species_;
  h5::Dataset spin_;
  h5::Dataset le_shift_;
  h5::Dataset edges_;
  h5::Dataset le_offset_;
  std::int64_t frames_ = 0;
  double last_frame_time_ = 0.0;
  std::map<std::string, Element> observables_map_;
};

/// SI unit string in the H5MD units-module syntax: a decimal factor followed by unit symbols,
/// e.g. unit_string(0.0048, "m") == "0.0048 m". A factor of exactly 1 is omitted.
[[nodiscard]] std::string unit_string(double factor, const std::string& symbols);

}  // namespace granular::io
