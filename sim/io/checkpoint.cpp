/// @file checkpoint.cpp
#include "sim/io/checkpoint.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "sim/io/atomic_file.hpp"
#include "sim/io/flatten.hpp"
#include "sim/io/hdf5.hpp"

namespace granular::io {
namespace {

constexpr const char* kFormatName = "granular-checkpoint";
/// Oldest format this build reads (version 1: no checksums, no manifests, no particle count).
constexpr std::int64_t kOldestReadableVersion = 1;
constexpr const char* kManifestNames = "names";
constexpr const char* kManifestLengths = "lengths";

/// The counters, by name, in file order (one table instead of seven copies of the same code).
constexpr std::array<std::pair<const char*, std::int64_t core::EngineCounters::*>, 7> kCounters = {{
    {"events", &core::EngineCounters::events},
    {"collisions", &core::EngineCounters::collisions},
    {"cell_crossings", &core::EngineCounters::cell_crossings},
    {"invalid_events", &core::EngineCounters::invalid_events},
    {"regularised", &core::EngineCounters::regularised},
    {"steps", &core::EngineCounters::steps},
    {"force_evaluations", &core::EngineCounters::force_evaluations},
}};

using detail::flat_view;

void check_name(const std::string& kind, const std::string& name) {
  if (name.empty() || name == "." || name.find('/') != std::string::npos) {
    throw std::invalid_argument("checkpoint " + kind + " name '" + name +
                                "' must be non-empty, not '.', and contain no '/'");
  }
}

void check_array_lengths(const core::ParticleState& s) {
  const std::size_t n = s.size();
  const auto bad = [&](const std::string& field, std::size_t got) {
    throw std::invalid_argument("checkpoint state: '" + field + "' has " + std::to_string(got) +
                                " entries for " + std::to_string(n) + " particles");
  };
  if (s.v.size() != n) bad("v", s.v.size());
  if (s.image.size() != n) bad("image", s.image.size());
  if (s.species.size() != n) bad("species", s.species.size());
  if (!s.omega.empty() && s.omega.size() != n) bad("omega", s.omega.size());
  if (!s.le_shift_x.empty() && s.le_shift_x.size() != n) bad("le_shift_x", s.le_shift_x.size());
}

/// Every dataset of a checkpoint carries a Fletcher-32 checksum.
h5::DatasetOptions checked() {
  h5::DatasetOptions o;
  o.checksum = true;
  return o;
}

/// Writes one dataset under its checksum and closes it at once (checked): a write failure of
/// its data, which HDF5 may defer to the close, is reported here, with its cause.
template <typename T>
void put_dataset(const h5::Group& g, const std::string& name, std::span<const T> values,
                 std::vector<std::uint64_t> shape = {}) {
  g.write_dataset(name, values, std::move(shape), checked()).close();
}

/// Puts named arrays into one group as they come, each under its checksum, and at the end the
/// group's manifest (names and lengths).
class GroupSink final : public core::RestartSink {
 public:
  GroupSink(h5::Group g, std::string kind) : g_(std::move(g)), kind_(std::move(kind)) {}
  void real(const std::string& name, std::span<const double> values) override { put(name, values); }
  void integer(const std::string& name, std::span<const std::int64_t> values) override {
    put(name, values);
  }
  void real_rows(const std::string& name, std::size_t rows, std::size_t per_row,
                 const RowFill<double>& fill) override {
    put_rows(name, rows, per_row, fill);
  }
  void integer_rows(const std::string& name, std::size_t rows, std::size_t per_row,
                    const RowFill<std::int64_t>& fill) override {
    put_rows(name, rows, per_row, fill);
  }
  void finish() const {
    g_.set_attr(kManifestNames, std::span<const std::string>(names_));
    g_.set_attr(kManifestLengths, std::span<const std::int64_t>(lengths_));
  }

 private:
  /// Rows of an array taken in blocks (kBlockRows) into an extendible dataset under its
  /// checksum: the same flat array on reading as put() writes, with a block in memory at a time.
  template <typename T>
  void put_rows(const std::string& name, std::size_t rows, std::size_t per_row,
                const RowFill<T>& fill) {
    constexpr std::size_t kBlockRows = 16384;
    const std::size_t total = rows * per_row;
    if (total == 0) {
      put(name, std::span<const T>());
      return;
    }
    claim(name);
    h5::DatasetOptions o = checked();
    o.extendible = true;
    o.chunk = {static_cast<std::uint64_t>(std::min(total, kBlockRows * per_row))};
    h5::Dataset d = g_.create_dataset(name, h5::dtype_of<T>(), {0}, o);
    std::vector<T> block;
    block.reserve(std::min(rows, kBlockRows) * per_row);
    for (std::size_t k0 = 0; k0 < rows; k0 += kBlockRows) {
      const std::size_t k1 = std::min(rows, k0 + kBlockRows);
      block.clear();
      for (std::size_t k = k0; k < k1; ++k) fill(k, block);
      if (block.size() != (k1 - k0) * per_row)
        throw std::logic_error("checkpoint " + kind_ + ": array '" + name + "' rows are not " +
                               std::to_string(per_row) + " values long");
      d.append(std::span<const T>(block));
    }
    d.close();
    names_.push_back(name);
    lengths_.push_back(static_cast<std::int64_t>(total));
  }

  /// Checks a new array's name (valid, not given before).
  void claim(const std::string& name) const {
    check_name(kind_, name);
    if (std::find(names_.begin(), names_.end(), name) != names_.end())
      throw std::invalid_argument("checkpoint " + kind_ + ": array '" + name + "' given twice");
  }

  template <typename T>
  void put(const std::string& name, std::span<const T> values) {
    claim(name);
    put_dataset(g_, name, values);
    names_.push_back(name);
    lengths_.push_back(static_cast<std::int64_t>(values.size()));
  }
  h5::Group g_;
  std::string kind_;
  std::vector<std::string> names_;
  std::vector<std::int64_t> lengths_;
};

/// Puts the engine's restart arrays into the two groups of restart_extra (by element type).
class ExtraSink final : public core::RestartSink {
 public:
  ExtraSink(GroupSink& real, GroupSink& integer) : real_(real), integer_(integer) {}
  void real(const std::string& name, std::span<const double> values) override {
    real_.real(name, values);
  }
  void integer(const std::string& name, std::span<const std::int64_t> values) override {
    integer_.integer(name, values);
  }
  void real_rows(const std::string& name, std::size_t rows, std::size_t per_row,
                 const RowFill<double>& fill) override {
    real_.real_rows(name, rows, per_row, fill);
  }
  void integer_rows(const std::string& name, std::size_t rows, std::size_t per_row,
                    const RowFill<std::int64_t>& fill) override {
    integer_.integer_rows(name, rows, per_row, fill);
  }

 private:
  GroupSink& real_;
  GroupSink& integer_;
};

/// Writes the checkpoint into `file` (new, empty) and closes it. Every array goes from its
/// owner (the state, the engine's sink) straight into the file, without an intermediate copy
/// and without an image of the whole file in memory.
void build(h5::File file, const CheckpointSource& src) {
  const core::ParticleState& s = src.state;
  const std::uint64_t n = s.size();
  file.set_attr("format", kFormatName);
  file.set_attr("format_version", kCheckpointFormatVersion);

  const h5::Group meta = file.create_group("meta");
  meta.set_attr("engine", src.engine);
  meta.set_attr("code_version", src.code_version);
  meta.write_string_dataset("scene_toml", src.scene_toml, true).close();
  meta.write_string_dataset("rng_state", src.rng_state, true).close();

  const h5::Group state = file.create_group("state");
  state.set_attr("time", s.time);
  state.set_attr("shear_rate", s.box.shear_rate);
  state.set_attr("le_offset", s.box.le_offset);
  state.set_attr("bounded", static_cast<std::int64_t>(s.box.bounded ? 1 : 0));
  state.set_attr("flow_offset", s.box.flow_offset);
  state.set_attr("wall_shift_x", std::span<const double>(s.box.wall_shift_x));
  state.set_attr("le_offset_t0", s.box.le_offset_t0);
  state.set_attr("particle_count", static_cast<std::int64_t>(n));
  const std::array<double, 3> box = {s.box.length[0], s.box.length[1], s.box.length[2]};
  put_dataset(state, "box_length", std::span<const double>(box));
  put_dataset(state, "x", flat_view(s.x), {n, 3});
  put_dataset(state, "v", flat_view(s.v), {n, 3});
  put_dataset(state, "omega", flat_view(s.omega), {s.omega.size(), 3});
  put_dataset(state, "image", flat_view(s.image), {n, 3});
  put_dataset(state, "le_shift_x", std::span<const double>(s.le_shift_x));
  put_dataset(state, "species", std::span<const std::uint8_t>(s.species));

  const h5::Group counters = file.create_group("counters");
  for (const auto& [name, member] : kCounters) counters.set_attr(name, src.counters.*member);

  GroupSink real(file.create_group("restart_extra/real"), "restart_extra.real");
  GroupSink integer(file.create_group("restart_extra/integer"), "restart_extra.integer");
  ExtraSink extra(real, integer);
  if (src.extra) src.extra(extra);
  real.finish();
  integer.finish();
  GroupSink acc(file.create_group("accumulators"), "accumulator");
  for (const auto& [name, values] : src.accumulators) acc.real(name, values);
  acc.finish();
  file.close();  // checked: a failed flush of the last data is an error here
}

/// Removes the temporary file of a failed write (a regular file only: a directory of that name
/// is the user's and is left alone).
void remove_temp(const std::string& tmp) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(tmp, ec)) std::filesystem::remove(tmp, ec);
}

/// Typed access to the fields of one open checkpoint; every failure names path and field.
class Reader {
 public:
  Reader(std::string path, const h5::File& file) : path_(std::move(path)), file_(file) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw CheckpointError(path_, field, what);
  }

  template <typename F>
  auto guarded(const std::string& field, F&& f) const {
    try {
      return f();
    } catch (const h5::Hdf5Error& e) {
      fail(field, e.what());
    }
  }

  [[nodiscard]] h5::Group group(const std::string& field) const {
    return guarded(field, [&] {
      if (!file_.is_group(field)) fail(field, "missing group");
      return file_.open_group(field);
    });
  }

  [[nodiscard]] std::string attr_string(const h5::Object& obj, const std::string& where,
                                        const std::string& name) const {
    const std::string field = where + "@" + name;
    return guarded(field, [&] {
      if (!obj.has_attr(name)) fail(field, "missing attribute");
      return obj.attr_string(name);
    });
  }

  [[nodiscard]] double attr_double(const h5::Object& obj, const std::string& where,
                                   const std::string& name) const {
    const std::string field = where + "@" + name;
    return guarded(field, [&] {
      if (!obj.has_attr(name)) fail(field, "missing attribute");
      return obj.attr_double(name);
    });
  }

  [[nodiscard]] std::int64_t attr_int64(const h5::Object& obj, const std::string& where,
                                        const std::string& name) const {
    const std::string field = where + "@" + name;
    return guarded(field, [&] {
      if (!obj.has_attr(name)) fail(field, "missing attribute");
      return obj.attr_int64(name);
    });
  }

  [[nodiscard]] std::string string_dataset(const std::string& field) const {
    return guarded(field, [&] {
      if (!file_.is_dataset(field)) fail(field, "missing dataset");
      return file_.open_dataset(field).read_string();
    });
  }

  /// Reads a dataset of element type `type` whose trailing dimensions are `trailing` (the first
  /// dimension is free); returns the values and the first dimension.
  template <typename T>
  [[nodiscard]] std::pair<std::vector<T>, std::uint64_t> array(
      const std::string& field, h5::DType type, const std::vector<std::uint64_t>& trailing) const {
    return guarded(field, [&] {
      if (!file_.is_dataset(field)) fail(field, "missing dataset");
      const h5::Dataset d = file_.open_dataset(field);
      if (d.dtype() != type) fail(field, "unexpected element type");
      const auto shape = d.shape();
      if (shape.size() != trailing.size() + 1 ||
          !std::equal(trailing.begin(), trailing.end(), shape.begin() + 1)) {
        fail(field, "unexpected shape (rank " + std::to_string(shape.size()) + ")");
      }
      return std::make_pair(d.read<T>(), shape.front());
    });
  }

 private:
  std::string path_;
  const h5::File& file_;
};

std::vector<core::Vec3> to_vec3(const std::vector<double>& flat) {
  std::vector<core::Vec3> out(flat.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

std::vector<core::Int3> to_int3(const std::vector<std::int32_t>& flat) {
  std::vector<core::Int3> out(flat.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

/// Reads the named arrays of one group. With `manifest` (format >= 2) the group's names and
/// lengths attributes must list exactly the datasets present, with their lengths: a dataset
/// that was removed, added, shortened or extended after writing is reported.
template <typename T>
std::map<std::string, std::vector<T>> read_named(const Reader& r, const std::string& where,
                                                 h5::DType type, bool manifest) {
  std::map<std::string, std::vector<T>> out;
  const h5::Group g = r.group(where);
  for (const auto& name : r.guarded(where, [&] { return g.members(); })) {
    out.emplace(name, r.array<T>(where + "/" + name, type, {}).first);
  }
  if (!manifest) return out;
  const std::string names_field = where + "@" + kManifestNames;
  const std::string lengths_field = where + "@" + kManifestLengths;
  if (!r.guarded(names_field, [&] { return g.has_attr(kManifestNames); })) {
    r.fail(names_field, "missing attribute");
  }
  if (!r.guarded(lengths_field, [&] { return g.has_attr(kManifestLengths); })) {
    r.fail(lengths_field, "missing attribute");
  }
  const auto names = r.guarded(names_field, [&] { return g.attr_string_array(kManifestNames); });
  const auto lengths =
      r.guarded(lengths_field, [&] { return g.attr_int64_array(kManifestLengths); });
  if (names.size() != lengths.size()) {
    r.fail(lengths_field, std::to_string(lengths.size()) + " lengths for " +
                              std::to_string(names.size()) + " names");
  }
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto it = out.find(names[k]);
    if (it == out.end()) r.fail(where + "/" + names[k], "missing dataset (listed in the manifest)");
    if (static_cast<std::int64_t>(it->second.size()) != lengths[k]) {
      r.fail(where + "/" + names[k], "has " + std::to_string(it->second.size()) +
                                         " values, the manifest records " +
                                         std::to_string(lengths[k]));
    }
  }
  if (out.size() != names.size()) {
    for (const auto& [name, values] : out) {
      if (std::find(names.begin(), names.end(), name) == names.end()) {
        r.fail(where + "/" + name, "dataset not listed in the manifest");
      }
    }
  }
  return out;
}

}  // namespace

void write_checkpoint(const std::string& path, const CheckpointSource& src) {
  check_array_lengths(src.state);
  // Written in place into path.tmp (the file is never whole in memory), then synced and renamed
  // over path: a reader sees the previous checkpoint or the new one, never a partial file.
  const std::string tmp = path + ".tmp";
  try {
    build(h5::File::create(tmp, h5::FormatVersion::kV110), src);
  } catch (const h5::Hdf5Error& e) {
    remove_temp(tmp);
    // A failed system call under HDF5 (a full disk) is a std::system_error naming the file,
    // like every other failed write of the toolkit.
    if (e.os_error() > 0)
      throw std::system_error(e.os_error(), std::generic_category(), "write '" + tmp + "'");
    throw;
  } catch (...) {
    remove_temp(tmp);
    throw;
  }
  commit_file_atomically(tmp, path);
}

void write_checkpoint(const std::string& path, const CheckpointData& data) {
  // (The sinks check every name as it comes; a bad one removes the temporary file.)
  CheckpointSource src{data.state, {}, data.counters, data.engine, data.scene_toml,
                       data.code_version, data.rng_state, data.accumulators};
  src.extra = [&data](core::RestartSink& sink) {
    for (const auto& [name, v] : data.extra.real) sink.real(name, v);
    for (const auto& [name, v] : data.extra.integer) sink.integer(name, v);
  };
  write_checkpoint(path, src);
}

CheckpointData read_checkpoint(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw CheckpointError(path, "/", "no such file");
  if (!h5::is_hdf5(path)) throw CheckpointError(path, "/", "not an HDF5 file");
  h5::File file;
  try {
    file = h5::File::open(path);
  } catch (const h5::Hdf5Error& e) {
    throw CheckpointError(path, "/", e.what());
  }
  const Reader r(path, file);

  if (r.attr_string(file, "/", "format") != kFormatName) {
    r.fail("/@format", "not a granular checkpoint (expected '" + std::string(kFormatName) + "')");
  }
  const std::int64_t version = r.attr_int64(file, "/", "format_version");
  if (version < kOldestReadableVersion || version > kCheckpointFormatVersion) {
    r.fail("/@format_version", "format version " + std::to_string(version) +
                                   ", this build reads versions " +
                                   std::to_string(kOldestReadableVersion) + " to " +
                                   std::to_string(kCheckpointFormatVersion));
  }
  const bool format2 = version >= 2;  // manifests and particle count

  CheckpointData data;
  const h5::Group meta = r.group("/meta");
  data.engine = r.attr_string(meta, "/meta", "engine");
  data.code_version = r.attr_string(meta, "/meta", "code_version");
  data.scene_toml = r.string_dataset("/meta/scene_toml");
  data.rng_state = r.string_dataset("/meta/rng_state");

  const h5::Group state = r.group("/state");
  core::ParticleState& s = data.state;
  s.time = r.attr_double(state, "/state", "time");
  s.box.shear_rate = r.attr_double(state, "/state", "shear_rate");
  s.box.le_offset = r.attr_double(state, "/state", "le_offset");
  // Written since the bounded scenes; older checkpoints are all unbounded.
  if (state.has_attr("bounded")) {
    s.box.bounded = state.attr_int64("bounded") != 0;
    s.box.flow_offset = r.attr_double(state, "/state", "flow_offset");
  }
  // Written since runs could start from another run's state; absent means walls at 0.
  if (state.has_attr("wall_shift_x")) {
    const std::vector<double> w = state.attr_double_array("wall_shift_x");
    if (w.size() != 2) r.fail("/state@wall_shift_x", "expected 2 values");
    s.box.wall_shift_x = {w[0], w[1]};
  }
  // Written since states of other codes could carry a Lees-Edwards offset; absent means 0.
  if (state.has_attr("le_offset_t0")) s.box.le_offset_t0 = r.attr_double(state, "/state", "le_offset_t0");
  const auto [box, box_n] = r.array<double>("/state/box_length", h5::DType::kFloat64, {});
  if (box_n != 3) r.fail("/state/box_length", "expected 3 values");
  s.box.length = {box[0], box[1], box[2]};
  auto [x, n] = r.array<double>("/state/x", h5::DType::kFloat64, {3});
  if (format2) {
    const std::int64_t count = r.attr_int64(state, "/state", "particle_count");
    if (count < 0 || static_cast<std::uint64_t>(count) != n) {
      r.fail("/state/x", "holds " + std::to_string(n) + " particles, /state@particle_count is " +
                             std::to_string(count));
    }
  }
  s.x = to_vec3(x);
  const auto [v, nv] = r.array<double>("/state/v", h5::DType::kFloat64, {3});
  if (nv != n) r.fail("/state/v", "length differs from /state/x");
  s.v = to_vec3(v);
  const auto [omega, nw] = r.array<double>("/state/omega", h5::DType::kFloat64, {3});
  if (nw != 0 && nw != n) r.fail("/state/omega", "length is neither 0 nor that of /state/x");
  s.omega = to_vec3(omega);
  const auto [image, ni] = r.array<std::int32_t>("/state/image", h5::DType::kInt32, {3});
  if (ni != n) r.fail("/state/image", "length differs from /state/x");
  s.image = to_int3(image);
  auto [shift, nshift] = r.array<double>("/state/le_shift_x", h5::DType::kFloat64, {});
  if (nshift != 0 && nshift != n) {
    r.fail("/state/le_shift_x", "length is neither 0 nor that of /state/x");
  }
  s.le_shift_x = std::move(shift);
  auto [species, nspecies] = r.array<std::uint8_t>("/state/species", h5::DType::kUInt8, {});
  if (nspecies != n) r.fail("/state/species", "length differs from /state/x");
  s.species = std::move(species);

  const h5::Group counters = r.group("/counters");
  for (const auto& [name, member] : kCounters) {
    data.counters.*member = r.attr_int64(counters, "/counters", name);
  }

  data.extra.real = read_named<double>(r, "/restart_extra/real", h5::DType::kFloat64, format2);
  data.extra.integer =
      read_named<std::int64_t>(r, "/restart_extra/integer", h5::DType::kInt64, format2);
  data.accumulators = read_named<double>(r, "/accumulators", h5::DType::kFloat64, format2);
  return data;
}

}  // namespace granular::io
