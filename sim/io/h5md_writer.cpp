/// @file h5md_writer.cpp
#include "sim/io/h5md_writer.hpp"

#include <array>
#include <charconv>
#include <stdexcept>
#include <system_error>

#include "sim/io/flatten.hpp"
#include "sim/io/frame_export.hpp"

namespace granular::io {
namespace {

constexpr std::array<std::int64_t, 2> kH5mdVersion = {1, 1};
constexpr std::array<std::int64_t, 2> kUnitsModuleVersion = {1, 0};

using detail::flat_view;

std::vector<std::uint64_t> with_frames(std::vector<std::uint64_t> sample_shape) {
  sample_shape.insert(sample_shape.begin(), 0);
  return sample_shape;
}

}  // namespace

std::string unit_string(double factor, const std::string& symbols) {
  if (factor == 1.0) return symbols;
  // Shortest decimal (non-exponent) form that reads back as the same double; the units module
  // allows "an integer or a decimal fraction" as the numeric factor.
  std::array<char, 512> buf{};
  const auto res =
      std::to_chars(buf.data(), buf.data() + buf.size(), factor, std::chars_format::fixed);
  if (res.ec != std::errc()) throw std::invalid_argument("unit factor out of range");
  return std::string(buf.data(), res.ptr) + " " + symbols;
}

namespace {

/// /h5md (version, author, creator, units module) and /parameters (run metadata, the resolved
/// scene, the size of the reduced units): written into both files of a run.
void write_metadata(const h5::File& file, const H5mdHeader& header, const std::string& group_name,
                    const std::string& contents) {
  const h5::Group h5md = file.create_group("h5md");
  h5md.set_attr("version", std::span<const std::int64_t>(kH5mdVersion));
  h5md.create_group("author").set_attr("name", header.author.empty() ? "unknown" : header.author);
  const h5::Group creator = h5md.create_group("creator");
  creator.set_attr("name", "granular");
  creator.set_attr("version", header.code_version);
  const h5::Group units_module = h5md.create_group("modules/units");
  units_module.set_attr("version", std::span<const std::int64_t>(kUnitsModuleVersion));
  units_module.set_attr_vlen("system", "SI");

  const h5::Group params = file.create_group("parameters");
  params.set_attr("schema", "granular-h5md");
  params.set_attr("schema_version", kH5mdSchemaVersion);
  params.set_attr("engine", header.engine);
  params.set_attr("code_version", header.code_version);
  params.set_attr("seed", header.seed);
  params.set_attr("particle_group", group_name);
  params.set_attr("contents", contents);
  params.write_string_dataset("scene_toml", header.scene_toml);
  const h5::Group units = params.create_group("units");
  units.set_attr("length_m", header.units.length);
  units.set_attr("mass_kg", header.units.mass);
  units.set_attr("time_s", header.units.time);
  units.set_attr("description",
                 "/particles is in reduced units without unit attributes: length sigma = "
                 "length_m m, time time_s s, velocity sigma/time, spin 1/time (MDAnalysis: "
                 "H5MDReader(path, convert_units=False)); /observables carry H5MD unit strings "
                 "of scaled SI units");
}

}  // namespace

H5mdWriter::H5mdWriter(const std::string& path, const H5mdHeader& header,
                       const std::string& particle_group, const H5mdOptions& options)
    : path_(path), units_(header.units), group_name_(particle_group), options_(options) {
  if (group_name_.empty() || group_name_.find('/') != std::string::npos) {
    throw std::invalid_argument("H5MD particle group name '" + group_name_ +
                                "' must be non-empty and contain no '/'");
  }
  const bool separate = !options_.observables_path.empty();
  if (separate && options_.observables_path == path) {
    throw std::invalid_argument("H5MD observables file '" + path + "' is the trajectory file");
  }
  file_ = h5::File::create(path);
  write_metadata(file_, header, group_name_, separate ? "particles" : "particles, observables");
  particles_ = file_.create_group("particles/" + group_name_);
  if (separate) {
    observables_file_ = h5::File::create(options_.observables_path);
    write_metadata(observables_file_, header, group_name_, "observables");
    observables_ = observables_file_.create_group("observables");
    observables_file_.flush();
  } else {
    observables_ = file_.create_group("observables");
  }
  file_.flush();
}

H5mdWriter::~H5mdWriter() {
  try {
    close();
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): destructors must not throw
  }
}

void H5mdWriter::require_open() const {
  if (!file_.valid()) throw std::logic_error("H5MD file '" + path_ + "' is already closed");
}

void H5mdWriter::flush() {
  require_open();
  file_.flush();
  if (observables_file_.valid()) observables_file_.flush();
}

void H5mdWriter::close() {
  if (!file_.valid()) return;
  std::string first_error;
  const auto attempt = [&](auto&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      if (first_error.empty()) first_error = e.what();
    }
  };
  attempt([&] { file_.flush(); });
  if (observables_file_.valid()) attempt([&] { observables_file_.flush(); });
  // Datasets and groups before the file, so that the file closes last and for real.
  for (auto& [name, e] : observables_map_) {
    for (h5::Object* o : {static_cast<h5::Object*>(&e.step), static_cast<h5::Object*>(&e.time),
                          static_cast<h5::Object*>(&e.value), static_cast<h5::Object*>(&e.group)}) {
      attempt([&] { o->close(); });
    }
  }
  for (h5::Dataset* d : {&step_, &time_, &position_, &velocity_, &image_, &species_, &spin_,
                         &le_shift_, &edges_, &le_offset_}) {
    attempt([&] { d->close(); });
  }
  attempt([&] { particles_.close(); });
  attempt([&] { observables_.close(); });
  if (observables_file_.valid()) attempt([&] { observables_file_.close(); });
  attempt([&] { file_.close(); });
  if (!first_error.empty()) {
    const std::string also =
        options_.observables_path.empty() ? "" : " (or '" + options_.observables_path + "')";
    throw h5::Hdf5Error("H5MD file '" + path_ + "'" + also + " is incomplete: " + first_error);
  }
}

void H5mdWriter::create_trajectory(const core::ParticleState& state) {
  n_ = state.size();
  has_spin_ = !state.omega.empty();
  has_le_shift_ = !state.le_shift_x.empty();
  const std::uint64_t n = n_;
  const std::string base = "/particles/" + group_name_;
  h5::DatasetOptions scalar_series;
  scalar_series.extendible = true;
  h5::DatasetOptions particle_series = scalar_series;
  particle_series.deflate = options_.deflate;

  // The particle group is in the run's reduced units (sigma, the time unit, sigma/time), stated
  // once in /parameters/units; its datasets carry no `unit` attribute (optional in H5MD), so that
  // readers with a fixed unit table (MDAnalysis) read the values as they are.
  // position owns step and time; every other per-frame element hard-links them.
  const h5::Group position = particles_.create_group("position");
  step_ = position.create_dataset("step", h5::DType::kInt64, {0}, scalar_series);
  time_ = position.create_dataset("time", h5::DType::kFloat64, {0}, scalar_series);
  position_ = position.create_dataset("value", h5::DType::kFloat64, {0, n, 3}, particle_series);

  const auto element = [&](const std::string& name, h5::DType type,
                           const std::vector<std::uint64_t>& sample_shape,
                           const h5::DatasetOptions& opts) {
    const h5::Group g = particles_.create_group(name);
    g.hard_link(base + "/position/step", "step");
    g.hard_link(base + "/position/time", "time");
    return g.create_dataset("value", type, with_frames(sample_shape), opts);
  };
  velocity_ = element("velocity", h5::DType::kFloat64, {n, 3}, particle_series);
  image_ = element("image", h5::DType::kInt32, {n, 3}, particle_series);
  species_ = element("species", h5::DType::kUInt8, {n}, particle_series);
  if (has_spin_) {
    spin_ = element("spin", h5::DType::kFloat64, {n, 3}, particle_series);
    spin_.set_attr("description", "angular velocity omega of each particle (non-standard)");
  }
  if (has_le_shift_) {
    le_shift_ = element("le_shift_x", h5::DType::kFloat64, {n}, particle_series);
    le_shift_.set_attr("description",
                       "accumulated Lees-Edwards x shift from z wraps (non-standard); unwrapped "
                       "position = position + edges * image + (le_shift_x, 0, 0)");
  }

  const h5::Group box = particles_.create_group("box");
  box.set_attr("dimension", std::int64_t{3});
  // H5MD: "none" for an axis without periodicity (the walls' axis z).
  const std::array<std::string, 3> boundary = {"periodic", "periodic",
                                               state.box.bounded ? "none" : "periodic"};
  box.set_attr("boundary", std::span<const std::string>(boundary));
  box.set_attr("shear_rate", state.box.shear_rate);
  box.set_attr("shear_rate_description",
               state.box.bounded
                   ? "apparent shear rate between the walls (non-standard): wall speed "
                     "difference over the gap, flow along x, gradient along z, in 1/time"
                   : "imposed Lees-Edwards shear rate (non-standard): flow along x, gradient "
                     "along z, in units of 1/time");
  if (state.box.bounded) {
    box.set_attr("flow_offset", state.box.flow_offset);
    box.set_attr("flow_offset_description",
                 "mean of the two wall speeds along x (non-standard), in length/time: the "
                 "wall-to-wall linear profile is flow_offset + shear_rate z");
  }
  // H5MD: edges as a D x D matrix whose rows are the cell's edge vectors; the third one leans
  // by the Lees-Edwards offset (folded into [-Lx/2, Lx/2), io::export_tilt).
  edges_ = element("box/edges", h5::DType::kFloat64, {3, 3}, scalar_series);
  le_offset_ = element("box/lees_edwards_offset", h5::DType::kFloat64, {}, scalar_series);
  le_offset_.set_attr("description",
                      "Lees-Edwards image offset along x of the images across z = +-Lz/2, in "
                      "[0, Lx) (non-standard)");
  trajectory_created_ = true;
}

void H5mdWriter::write_frame(const core::Sample& sample) {
  require_open();
  const core::ParticleState& s = sample.state;
  const std::size_t n = s.size();
  if (s.v.size() != n || s.image.size() != n || s.species.size() != n ||
      (!s.omega.empty() && s.omega.size() != n) ||
      (!s.le_shift_x.empty() && s.le_shift_x.size() != n)) {
    throw std::invalid_argument("H5MD frame for '" + path_ +
                                "': particle arrays of the state differ in length");
  }
  if (!trajectory_created_) create_trajectory(s);
  if (n != n_ || s.omega.empty() == has_spin_ || s.le_shift_x.empty() == has_le_shift_) {
    throw std::invalid_argument("H5MD frame for '" + path_ +
                                "': particle count or optional arrays differ from the first "
                                "frame");
  }
  if (frames_ > 0 && !(s.time > last_frame_time_)) {
    throw std::invalid_argument("H5MD frame for '" + path_ + "': time " + std::to_string(s.time) +
                                " does not follow the previous frame time " +
                                std::to_string(last_frame_time_));
  }
  const std::int64_t step = frames_;
  step_.append(std::span<const std::int64_t>(&step, 1));
  time_.append(std::span<const double>(&s.time, 1));
  position_.append(flat_view(s.x));
  velocity_.append(flat_view(s.v));
  image_.append(flat_view(s.image));
  species_.append(std::span<const std::uint8_t>(s.species));
  if (has_spin_) spin_.append(flat_view(s.omega));
  if (has_le_shift_) le_shift_.append(std::span<const double>(s.le_shift_x));
  const std::array<double, 9> edges = {s.box.length[0], 0.0, 0.0, 0.0, s.box.length[1], 0.0,
                                       export_tilt(s.box), 0.0, s.box.length[2]};
  edges_.append(std::span<const double>(edges));
  le_offset_.append(std::span<const double>(&s.box.le_offset, 1));
  ++frames_;
  last_frame_time_ = s.time;
  file_.flush();
}

void H5mdWriter::on_finish(const core::Sample& sample) {
  if (frames_ == 0 || sample.state.time != last_frame_time_) write_frame(sample);
  flush();
}

H5mdWriter::Element& H5mdWriter::observable(const std::string& name,
                                            const std::vector<std::uint64_t>& shape) {
  require_open();
  auto it = observables_map_.find(name);
  if (it != observables_map_.end()) {
    if (it->second.shape != shape) {
      throw std::invalid_argument("H5MD observable '" + name + "' in '" + path_ +
                                  "': sample shape differs from the first sample");
    }
    return it->second;
  }
  if (name.empty() || name.front() == '/' || name.back() == '/') {
    throw std::invalid_argument("H5MD observable name '" + name + "' is not a relative path");
  }
  Element e;
  h5::DatasetOptions series;
  series.extendible = true;
  e.group = observables_.create_group(name);
  e.step = e.group.create_dataset("step", h5::DType::kInt64, {0}, series);
  e.time = e.group.create_dataset("time", h5::DType::kFloat64, {0}, series);
  e.time.set_attr_vlen("unit", unit_string(units_.time, "s"));
  e.value = e.group.create_dataset("value", h5::DType::kFloat64, with_frames(shape), series);
  e.shape = shape;
  return observables_map_.emplace(name, std::move(e)).first->second;
}

void H5mdWriter::write_observable(const std::string& name, std::int64_t step, double time,
                                  std::span<const double> values,
                                  const std::vector<std::uint64_t>& shape) {
  std::uint64_t count = 1;
  for (const auto d : shape) count *= d;
  if (count != values.size() || count == 0) {
    throw std::invalid_argument("H5MD observable '" + name + "': " + std::to_string(values.size()) +
                                " values do not fill the sample shape");
  }
  Element& e = observable(name, shape);
  if (e.samples > 0 && (step < e.last_step || time < e.last_time)) {
    throw std::invalid_argument("H5MD observable '" + name + "': step/time " +
                                std::to_string(step) + "/" + std::to_string(time) +
                                " precede the previous sample");
  }
  e.step.append(std::span<const std::int64_t>(&step, 1));
  e.time.append(std::span<const double>(&time, 1));
  e.value.append(values);
  e.last_step = step;
  e.last_time = time;
  ++e.samples;
}

void H5mdWriter::write_observable(const std::string& name, std::int64_t step, double time,
                                  double value) {
  write_observable(name, step, time, std::span<const double>(&value, 1), {});
}

void H5mdWriter::write_observable(const std::string& name, std::int64_t step, double time,
                                  const core::Vec3& value) {
  const std::array<double, 3> v = {value[0], value[1], value[2]};
  write_observable(name, step, time, std::span<const double>(v), {3});
}

void H5mdWriter::write_observable(const std::string& name, std::int64_t step, double time,
                                  const core::Mat3& value) {
  std::array<double, 9> m{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[static_cast<std::size_t>(3 * i + j)] = value(i, j);
  }
  write_observable(name, step, time, std::span<const double>(m), {3, 3});
}

void H5mdWriter::set_observable_unit(const std::string& name, const std::string& unit) {
  require_open();
  const auto it = observables_map_.find(name);
  if (it == observables_map_.end()) {
    throw std::invalid_argument("H5MD observable '" + name + "' has no sample yet");
  }
  it->second.value.set_attr_vlen("unit", unit);
}

}  // namespace granular::io
