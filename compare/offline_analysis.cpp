/// @file offline_analysis.cpp
#include "compare/offline_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "compare/signal_json.hpp"
#include "sim/core/error.hpp"
#include "sim/core/observables/bond_order.hpp"
#include "sim/core/observables/displacement.hpp"
#include "sim/core/observables/layer_profiles.hpp"
#include "sim/core/observables/mixing.hpp"
#include "sim/core/observables/signal_pdf.hpp"
#include "sim/core/observables/structure_factor.hpp"
#include "sim/core/observables/velocity_pdf.hpp"
#include "sim/core/observables/wavelet.hpp"
#include "sim/io/atomic_file.hpp"
#include "sim/io/frame_export.hpp"
#include "sim/io/hdf5.hpp"
#include "compare/validation/json_number.hpp"

namespace granular::compare {
namespace {

namespace obs = core::observables;
namespace h5 = io::h5;
using nlohmann::json;
using compare::validation::num;


AnalysisOutput output(const json& j, const std::string& text) { return {j.dump(2), text}; }

/// A uniformly sampled time series: from a CSV file (header line, then "time [s], value"), or
/// an observable of the toolkit's H5MD output, "FILE.h5:NAME" or "FILE.h5:NAME[k]" for
/// component k of a vector observable (e.g. wall_top/P_star_az[2] = P*_zz of the top wall);
/// H5MD times are converted to seconds with the time unit of the file.
struct Signal {
  std::string source;
  std::vector<double> t;  ///< [s]
  std::vector<double> v;
};

bool is_signal_source(const std::string& s) {
  const auto dot = s.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : s.substr(dot);
  return s.find(".h5:") != std::string::npos || ext == ".csv" || ext == ".CSV";
}

Signal read_csv_signal(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Signal s;
  s.source = path;
  std::string line;
  std::size_t row = 0;
  std::getline(in, line);  // header
  ++row;
  while (std::getline(in, line)) {
    ++row;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double t = 0.0, v = 0.0;
    if (!(fields >> t >> v))
      throw std::runtime_error(path + ":" + std::to_string(row) + ": expected two numbers (time in s, value)");
    s.t.push_back(t);
    s.v.push_back(v);
  }
  return s;
}

Signal read_h5md_signal(const std::string& spec) {
  const auto colon = spec.find(".h5:");
  const std::string file = spec.substr(0, colon + 3);
  std::string name = spec.substr(colon + 4);
  long component = -1;
  if (const auto br = name.find('['); br != std::string::npos) {
    if (name.back() != ']') throw std::runtime_error(spec + ": write a component as NAME[k]");
    component = std::stol(name.substr(br + 1, name.size() - br - 2));
    name = name.substr(0, br);
  }
  const h5::File f = h5::File::open(file);
  const std::string group = "observables/" + name;
  if (!f.exists("observables"))
    throw std::runtime_error(file + ": no /observables in this file (runs write their time series to "
                             "observables.h5 beside trajectory.h5): give OUT/observables.h5:" + name);
  if (!f.exists(group + "/value"))
    throw std::runtime_error(file + ": no observable '" + name + "' (/" + group + "/value)");
  const h5::Dataset value = f.open_dataset(group + "/value");
  const h5::Dataset time = f.open_dataset(group + "/time");
  const std::vector<std::uint64_t> shape = value.shape();
  std::uint64_t per = 1;
  for (std::size_t d = 1; d < shape.size(); ++d) per *= shape[d];
  if (per > 1 && component < 0)
    throw std::runtime_error(spec + ": each sample holds " + std::to_string(per) +
                             " values; choose one as " + name + "[k], k = 0.." + std::to_string(per - 1));
  if (component >= static_cast<long>(per))
    throw std::runtime_error(spec + ": component " + std::to_string(component) + " of " + std::to_string(per));
  // The time unit, e.g. "0.25 s" (1 / gamma_dot).
  double unit = 1.0;
  if (time.has_attr("unit")) {
    std::istringstream u(time.attr_string("unit"));
    std::string s_unit;
    if (!(u >> unit >> s_unit) || s_unit != "s") throw std::runtime_error(file + ": time unit '" + time.attr_string("unit") + "' is not '<number> s'");
  }
  Signal s;
  s.source = spec;
  s.t = time.read<double>();
  for (auto& t : s.t) t *= unit;
  const std::vector<double> all = value.read<double>();
  const std::size_t c = component < 0 ? 0 : static_cast<std::size_t>(component);
  for (std::size_t k = 0; k < s.t.size(); ++k) s.v.push_back(all[k * per + c]);
  return s;
}

/// pdf | cwt of a signal.
AnalysisOutput analyze_signal(const AnalyzeArgs& a) {
  Signal s = a.file.find(".h5:") != std::string::npos ? read_h5md_signal(a.file) : read_csv_signal(a.file);
  // The time window (seconds for signals).
  Signal w;
  w.source = s.source;
  for (std::size_t k = 0; k < s.t.size(); ++k)
    if (s.t[k] >= a.t_from && s.t[k] <= a.t_to) {
      w.t.push_back(s.t[k]);
      w.v.push_back(s.v[k]);
    }
  if (w.t.size() < 8) throw std::runtime_error(a.file + ": " + std::to_string(w.t.size()) + " samples in the window, at least 8 needed");
  json j = {{"source", w.source}, {"analysis", a.observable}, {"samples", w.t.size()},
            {"t_first_s", w.t.front()}, {"t_last_s", w.t.back()}};
  std::ostringstream txt;
  char buf[512];
  txt << "# " << w.source << ": " << a.observable << " of " << w.t.size() << " samples, t in ["
      << w.t.front() << ", " << w.t.back() << "] s\n";
  if (a.observable == "pdf") {
    const obs::SignalPdf p = obs::signal_pdf(w.v, a.signal_bins);
    j.update(compare::signal_pdf_json(p));
    for (const obs::DistributionFit* f : {&p.gaussian, &p.exponential}) {
      std::snprintf(buf, sizeof buf, "# %-11s %s = %.6g, %s = %.6g; log-likelihood/sample %.5f, KS distance %.4f\n",
                    f->law.c_str(), f->names[0].c_str(), f->values[0], f->names[1].c_str(),
                    f->values[1], f->log_likelihood, f->ks_distance);
      txt << buf;
    }
    std::snprintf(buf, sizeof buf, "# KS distance scale 1/sqrt(n) = %.4f\n#   lo          hi     density\n",
                  1.0 / std::sqrt(static_cast<double>(p.samples)));
    txt << buf;
    for (std::size_t k = 0; k < p.density.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%10.5g %10.5g %10.5g\n", p.edges[k], p.edges[k + 1], p.density[k]);
      txt << buf;
    }
  } else {
    const double dt = (w.t.back() - w.t.front()) / static_cast<double>(w.t.size() - 1);
    for (std::size_t k = 1; k < w.t.size(); ++k)
      if (std::abs(w.t[k] - w.t[k - 1] - dt) > 1e-6 * dt)
        throw std::runtime_error(a.file + ": the wavelet transform needs equally spaced samples; sample " +
                                 std::to_string(k) + " is off the spacing " + std::to_string(dt) + " s");
    obs::CwtOptions o;
    o.omega0 = a.omega0;
    o.periods = a.periods;
    o.period_min = a.period_min;
    o.period_max = a.period_max;
    const obs::CwtResult r = obs::morlet_cwt(w.v, dt, w.t.front(), o);
    const std::size_t stride = compare::column_stride(r.time.size(), a.max_times);
    j["omega0"] = a.omega0;
    j["dt_s"] = dt;
    j["periods_s"] = r.period;
    j["scales_s"] = r.scale;
    j["times_s"] = compare::every(r.time, stride);
    j["time_stride"] = stride;
    j["modulus"] = compare::modulus_map(r, stride);
    j["coi_period_s"] = r.coi;
    j["ridge_time"] = r.time;
    j["ridge_period"] = r.ridge_period;
    txt << "# Morlet w0 = " << a.omega0 << ", " << r.period.size() << " periods in [" << r.period.front()
        << ", " << r.period.back() << "] s; ridge (period of maximum modulus) against time,\n"
        << "# '*' where that period lies inside the cone of influence\n#        t [s]   period [s]\n";
    const std::size_t step = std::max<std::size_t>(1, r.time.size() / 50);
    for (std::size_t k = 0; k < r.time.size(); k += step) {
      std::snprintf(buf, sizeof buf, "%14.6g %12.6g%s\n", r.time[k], r.ridge_period[k],
                    r.ridge_period[k] > r.coi[k] ? " *" : "");
      txt << buf;
    }
  }
  return output(j, txt.str());
}


json estimates(const std::vector<obs::Estimate>& v) {
  json m = json::array(), e = json::array();
  for (const auto& x : v) {
    m.push_back(num(x.mean));
    e.push_back(num(x.error));
  }
  return {{"mean", m}, {"error", e}};
}

/// Frame-by-frame reader of the H5MD particle group.
class H5mdTrajectory {
 public:
  explicit H5mdTrajectory(const std::string& path) : file_(h5::File::open(path)) {
    const h5::Group params = file_.open_group("parameters");
    if (params.attr_string("schema") != "granular-h5md")
      throw std::runtime_error(path + ": not a granular H5MD file (/parameters@schema)");
    group_ = "particles/" + params.attr_string("particle_group");
    const h5::Group p = file_.open_group(group_);
    position_ = p.open_dataset("position/value");
    velocity_ = p.open_dataset("velocity/value");
    image_ = p.open_dataset("image/value");
    species_ = p.open_dataset("species/value");
    edges_ = p.open_dataset("box/edges/value");
    offset_ = p.open_dataset("box/lees_edwards_offset/value");
    if (p.exists("spin")) spin_ = p.open_dataset("spin/value");
    if (p.exists("le_shift_x")) le_shift_ = p.open_dataset("le_shift_x/value");
    const h5::Group box = p.open_group("box");
    shear_rate_ = box.attr_double("shear_rate");
    // Between walls z is not periodic (H5MD boundary "none") and the walls' mean speed is given.
    bounded_ = box.attr_string_array("boundary").at(2) == "none";
    if (bounded_ && box.has_attr("flow_offset")) flow_offset_ = box.attr_double("flow_offset");
    times_ = p.open_dataset("position/time").read<double>();
    if (p.exists("position/step")) steps_ = p.open_dataset("position/step").read<std::int64_t>();
    const h5::Group units = params.open_group("units");
    length_m_ = units.attr_double("length_m");
    time_s_ = units.attr_double("time_s");
  }
  /// The step number of frame f (0 when the file has none).
  [[nodiscard]] std::int64_t step(std::size_t f) const { return f < steps_.size() ? steps_[f] : 0; }
  /// The reduced units: sigma in m and the time unit in s.
  [[nodiscard]] double length_m() const { return length_m_; }
  [[nodiscard]] double time_s() const { return time_s_; }
  [[nodiscard]] std::size_t frames() const { return times_.size(); }
  [[nodiscard]] const std::vector<double>& times() const { return times_; }
  [[nodiscard]] double shear_rate() const { return shear_rate_; }

  [[nodiscard]] core::ParticleState frame(std::size_t f) const {
    core::ParticleState s;
    s.time = times_[f];
    // Schema 2: the 3 x 3 matrix of edge vectors (rows); schema 1: the 3 edge lengths.
    const auto e = edges_.read_row<double>(f);
    if (e.size() == 9)
      s.box.length = core::Vec3(e[0], e[4], e[8]);
    else
      s.box.length = core::Vec3(e.at(0), e.at(1), e.at(2));
    s.box.shear_rate = shear_rate_;
    s.box.bounded = bounded_;
    s.box.flow_offset = flow_offset_;
    s.box.le_offset = offset_.read_row<double>(f).at(0);
    const auto x = position_.read_row<double>(f);
    const auto v = velocity_.read_row<double>(f);
    const auto im = image_.read_row<std::int32_t>(f);
    const std::size_t n = x.size() / 3;
    s.x.resize(n);
    s.v.resize(n);
    s.image.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      s.x[i] = core::Vec3(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
      s.v[i] = core::Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
      s.image[i] = core::Int3(im[3 * i], im[3 * i + 1], im[3 * i + 2]);
    }
    s.species = species_.read_row<std::uint8_t>(f);
    if (spin_.valid()) {
      const auto w = spin_.read_row<double>(f);
      s.omega.resize(n);
      for (std::size_t i = 0; i < n; ++i) s.omega[i] = core::Vec3(w[3 * i], w[3 * i + 1], w[3 * i + 2]);
    }
    if (le_shift_.valid()) s.le_shift_x = le_shift_.read_row<double>(f);
    return s;
  }

 private:
  h5::File file_;
  std::string group_;
  h5::Dataset position_, velocity_, image_, species_, edges_, offset_, spin_, le_shift_;
  double shear_rate_ = 0.0;
  bool bounded_ = false;
  double flow_offset_ = 0.0;
  std::vector<double> times_;
  std::vector<std::int64_t> steps_;
  double length_m_ = 1.0, time_s_ = 1.0;
};

/// Frames in [t_from, t_to]; for time-correlation observables, the longest run of equally
/// spaced frames from the first (the writer adds a final frame at the end of a run, which is
/// usually off the snapshot grid).
std::vector<std::size_t> select_frames(const H5mdTrajectory& t, const AnalyzeArgs& a, bool equal_spacing,
                                       std::string* note) {
  std::vector<std::size_t> out;
  for (std::size_t f = 0; f < t.frames(); ++f)
    if (t.times()[f] >= a.t_from && t.times()[f] <= a.t_to) out.push_back(f);
  if (equal_spacing && out.size() > 2) {
    const double h = t.times()[out[1]] - t.times()[out[0]];
    std::size_t k = 2;
    while (k < out.size() && std::abs(t.times()[out[k]] - t.times()[out[k - 1]] - h) <= 1e-6 * h) ++k;
    if (k < out.size() && note)
      *note = "dropped " + std::to_string(out.size() - k) + " frame(s) off the equal spacing " + std::to_string(h);
    out.resize(k);
  }
  return out;
}

/// `export`: the selected frames as extended XYZ or a LAMMPS dump, written to a temporary file
/// and renamed over --output when complete (an existing file only with --force).
AnalysisOutput export_frames(const H5mdTrajectory& traj, const AnalyzeArgs& a) {
  const io::ExportFormat format = io::parse_export_format(a.format);
  if (a.output.empty()) throw std::runtime_error("export needs --output FILE");
  if (!a.force && std::filesystem::exists(a.output))
    throw std::runtime_error("export: '" + a.output + "' exists (use --force to replace it)");
  const std::vector<std::size_t> frames = select_frames(traj, a, false, nullptr);
  if (frames.empty()) throw std::runtime_error("no frames in the requested time window");
  io::ExportOptions o;
  o.unwrapped = a.unwrapped;
  o.length_unit = core::format_value(traj.length_m()) + " m";
  o.time_unit = core::format_value(traj.time_s()) + " s";
  const std::string tmp = a.output + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("export: cannot create '" + tmp + "'");
    try {
      for (const std::size_t f : frames) {
        o.step = traj.step(f);
        const core::ParticleState s = traj.frame(f);
        if (format == io::ExportFormat::kExtxyz)
          io::write_extxyz_frame(out, s, o);
        else
          io::write_lammps_dump_frame(out, s, o);
      }
      out.flush();
      if (!out) throw std::runtime_error("export: write to '" + tmp + "' failed");
    } catch (...) {
      out.close();
      std::filesystem::remove(tmp);
      throw;
    }
  }
  io::commit_file_atomically(tmp, a.output);
  json j = {{"file", a.file}, {"observable", "export"}, {"format", a.format}, {"output", a.output},
            {"frames", frames.size()}, {"t_first", traj.times()[frames.front()]},
            {"t_last", traj.times()[frames.back()]}, {"unwrapped", a.unwrapped}};
  std::ostringstream txt;
  txt << "# " << a.file << ": wrote " << frames.size() << " frame(s) as " << a.format << " to "
      << a.output << " (" << (a.unwrapped ? "unwrapped" : "wrapped") << " positions, t* in ["
      << traj.times()[frames.front()] << ", " << traj.times()[frames.back()] << "], units sigma = "
      << o.length_unit << ", time " << o.time_unit << ")\n";
  return output(j, txt.str());
}

}  // namespace

namespace {

using Args = AnalyzeArgs;
using OptionKind = AnalyzeOption::Kind;

AnalyzeOption option(std::string name, OptionKind kind, std::string help, bool show_default = true,
                     std::string python_name = "") {
  AnalyzeOption o;
  if (python_name.empty()) {
    python_name = name;
    for (char& c : python_name)
      if (c == '-') c = '_';
  }
  o.name = std::move(name);
  o.python_name = std::move(python_name);
  o.kind = kind;
  o.help = std::move(help);
  o.show_default = show_default;
  return o;
}
AnalyzeOption count(std::string name, std::string help, std::function<std::size_t&(Args&)> f, bool show = true) {
  AnalyzeOption o = option(std::move(name), OptionKind::kCount, std::move(help), show);
  o.count = std::move(f);
  return o;
}
AnalyzeOption number(std::string name, std::string help, std::function<double&(Args&)> f, bool show = true,
                     std::string python_name = "") {
  AnalyzeOption o = option(std::move(name), OptionKind::kNumber, std::move(help), show, std::move(python_name));
  o.number = std::move(f);
  return o;
}
AnalyzeOption text(std::string name, std::string help, std::function<std::string&(Args&)> f, bool show = true) {
  AnalyzeOption o = option(std::move(name), OptionKind::kText, std::move(help), show);
  o.text = std::move(f);
  return o;
}
AnalyzeOption flag(std::string name, std::string help, std::function<bool&(Args&)> f) {
  AnalyzeOption o = option(std::move(name), OptionKind::kFlag, std::move(help), false);
  o.flag = std::move(f);
  return o;
}

std::vector<AnalyzeOption> make_analyze_options() {
  std::vector<AnalyzeOption> o = {
      count("layers", "Layers along z (profiles, pdf, mixing)", [](Args& a) -> std::size_t& { return a.layers; }),
      number("cutoff", "Q6 bond cutoff in sigma", [](Args& a) -> double& { return a.cutoff; }),
      count("max-lag", "MSD lags in frames (default frames/4)", [](Args& a) -> std::size_t& { return a.max_lag; },
            false),
      count("modes", "S(k_z): modes k = 2 pi m / L_z, m = 1..M", [](Args& a) -> std::size_t& { return a.modes; }),
      number("from", "First frame time t* (signals: first sample time in s)",
             [](Args& a) -> double& { return a.t_from; }, false, "t_from"),
      number("to", "Last frame time t* (signals: last sample time in s)", [](Args& a) -> double& { return a.t_to; },
             false, "t_to"),
      number("range", "PDF range [-r, r]", [](Args& a) -> double& { return a.velocity_range; }),
      count("bins", "PDF bins (odd)", [](Args& a) -> std::size_t& { return a.bins; }),
      number("tracer-slab",
             "msd: tracers are the grains with |z/L_z| below this at each origin (default 0.1 between walls, "
             "all grains otherwise; 0 = all)",
             [](Args& a) -> double& { return a.tracer_slab; }, false),
      count("signal-bins", "signal pdf: bins over [min, max]", [](Args& a) -> std::size_t& { return a.signal_bins; }),
      count("periods", "cwt: Fourier periods, geometric", [](Args& a) -> std::size_t& { return a.periods; }),
      number("period-min", "cwt: smallest period [s] (default 4 dt)", [](Args& a) -> double& { return a.period_min; },
             false),
      number("period-max", "cwt: largest period [s] (default duration / 3)",
             [](Args& a) -> double& { return a.period_max; }, false),
      number("omega0", "cwt: Morlet centre frequency", [](Args& a) -> double& { return a.omega0; }),
      count("max-times", "cwt --json: modulus map columns at most", [](Args& a) -> std::size_t& { return a.max_times; }),
      text("format", "export: extxyz | lammps-dump", [](Args& a) -> std::string& { return a.format; }),
      text("output", "export: the file to write", [](Args& a) -> std::string& { return a.output; }, false),
      flag("unwrapped", "export: positions continuous in time (image and Lees-Edwards shifts undone)",
           [](Args& a) -> bool& { return a.unwrapped; }),
      flag("force", "export: replace an existing --output file", [](Args& a) -> bool& { return a.force; }),
  };
  for (AnalyzeOption& x : o)
    if (x.name == "output") x.alias = "-o";
  return o;
}

}  // namespace

const std::vector<AnalyzeOption>& analyze_options() {
  static const std::vector<AnalyzeOption> options = make_analyze_options();
  return options;
}

AnalysisOutput analyze(const AnalyzeArgs& a) {
  if (is_signal_source(a.file)) {
    if (a.observable != "pdf" && a.observable != "cwt")
      throw std::runtime_error("a signal (" + a.file + ") takes pdf or cwt, not '" + a.observable + "'");
    return analyze_signal(a);
  }
  if (a.observable == "cwt")
    throw std::runtime_error("cwt analyses a signal: give FILE.csv or FILE.h5:OBSERVABLE[k], e.g. " +
                             a.file + ":wall_top/P_star_az[2]");
  if (a.observable == "free_times" || a.observable == "free_time")
    throw std::runtime_error(
        "free times are on-line only: they need every collision, which a trajectory file does not "
        "hold. Use `granular validate` (free_time_alpha, mean_free_time_star) or attach "
        "core::observables::FreeTimeObserver to a run");
  const H5mdTrajectory traj(a.file);
  if (traj.frames() == 0) throw std::runtime_error(a.file + ": no trajectory frames");
  if (a.observable == "export") {
    return export_frames(traj, a);
  }
  const bool correlation = a.observable == "msd";
  std::string note;
  const std::vector<std::size_t> frames = select_frames(traj, a, correlation, &note);
  if (frames.empty()) throw std::runtime_error("no frames in the requested time window");
  const core::ParticleState first = traj.frame(frames.front());
  const obs::LayerGrid grid = obs::LayerGrid::from_box(first.box, a.layers);
  json j = {{"file", a.file}, {"observable", a.observable}, {"frames", frames.size()},
            {"t_first", traj.times()[frames.front()]}, {"t_last", traj.times()[frames.back()]},
            {"n_particles", first.size()}};
  if (!note.empty()) j["note"] = note;
  std::ostringstream txt;
  char buf[512];
  txt << "# " << a.file << ": " << a.observable << " over " << frames.size() << " frames, t* in ["
      << traj.times()[frames.front()] << ", " << traj.times()[frames.back()] << "]\n";
  if (!note.empty()) txt << "# note: " << note << "\n";

  if (a.observable == "profiles") {
    obs::LayerProfileOptions o;
    o.grid = grid;
    o.affine_shear_rate = traj.shear_rate();
    o.block_count = std::min<std::size_t>(obs::BlockAverager::kDefaultBlocks, std::max<std::size_t>(2, frames.size() / 2));
    obs::LayerProfileObserver p(o);
    for (auto f : frames) p.add(traj.frame(f));
    const obs::LayerProfile r = p.result();
    j["z"] = r.z;
    j["solid_fraction"] = estimates(r.solid_fraction);
    j["velocity_x"] = estimates(r.velocity[0]);
    j["T_x"] = estimates(r.temperature[0]);
    j["T_y"] = estimates(r.temperature[1]);
    j["T_z"] = estimates(r.temperature[2]);
    j["T"] = estimates(r.temperature_mean);
    const bool spins = !first.omega.empty();
    if (spins) {
      j["spin_y"] = estimates(r.spin[1]);
      j["Theta"] = estimates(r.rotational_temperature_mean);
    }
    txt << "#        z      phi      v_x      T_x      T_y      T_z        T" << (spins ? "   omega_y    Theta" : "") << "\n";
    for (std::size_t l = 0; l < r.z.size(); ++l) {
      std::snprintf(buf, sizeof buf, "%10.4f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f", r.z[l],
                    r.solid_fraction[l].mean, r.velocity[0][l].mean, r.temperature[0][l].mean,
                    r.temperature[1][l].mean, r.temperature[2][l].mean, r.temperature_mean[l].mean);
      txt << buf;
      if (spins) {
        std::snprintf(buf, sizeof buf, " %9.4f %8.4f", r.spin[1][l].mean, r.rotational_temperature_mean[l].mean);
        txt << buf;
      }
      txt << "\n";
    }
  } else if (a.observable == "pdf") {
    obs::VelocityPdfOptions o;
    o.grid = grid;
    o.affine_shear_rate = traj.shear_rate();
    o.velocity_range = a.velocity_range;
    o.bins = a.bins;
    obs::VelocityPdfObserver p(o);
    for (auto f : frames) p.add(traj.frame(f));
    static const char* kAxes[3] = {"x", "y", "z"};
    txt << "# ln(-ln p/p0) = beta ln|c| + const, fitted over |c| in [0.5, 3] standard deviations\n";
    for (int d = 0; d < 3; ++d) {
      const obs::Histogram& h = p.velocity()[static_cast<std::size_t>(d)];
      const obs::Pdf pdf = h.pdf();
      double m2 = 0.0, w = 0.0;
      for (std::size_t k = 0; k < pdf.centres.size(); ++k) {
        m2 += pdf.counts[k] * pdf.centres[k] * pdf.centres[k];
        w += static_cast<double>(pdf.counts[k]);
      }
      const double sd = std::sqrt(m2 / std::max(1.0, w));
      json e = {{"centres", pdf.centres}, {"density", pdf.density}, {"sd", sd}};
      try {
        const obs::StretchedForm sf = obs::stretched_form(h);
        const obs::StretchedFit fit = obs::fit_stretched_exponent(sf, 0.5 * sd, 3.0 * sd);
        e["slope"] = fit.exponent;
        e["slope_error"] = fit.exponent_error;
        std::snprintf(buf, sizeof buf, "c_%s: sd %.4f, slope beta = %.3f +- %.3f (2 = Gaussian)\n", kAxes[d], sd,
                      fit.exponent, fit.exponent_error);
        txt << buf;
      } catch (const std::exception& ex) {
        txt << "c_" << kAxes[d] << ": " << ex.what() << "\n";
      }
      j[std::string("c_") + kAxes[d]] = e;
    }
  } else if (a.observable == "q6") {
    obs::BondOrderOptions o;
    o.cutoff = a.cutoff;
    o.block_count = std::min<std::size_t>(obs::BlockAverager::kDefaultBlocks, std::max<std::size_t>(2, frames.size() / 2));
    obs::BondOrderObserver b(o);
    json series = json::array();
    txt << "#        t*   N_b        Q6   Q6 sqrt(N_b)\n";
    for (auto f : frames) {
      const obs::BondOrderSample s = b.add(traj.frame(f));
      series.push_back({{"t", s.t}, {"bonds", s.bonds[0]}, {"q6", s.q[0]}, {"q6_sqrt_nb", s.q_sqrt_nb[0]}});
      std::snprintf(buf, sizeof buf, "%11.4f %5zu %9.5f %9.4f\n", s.t, s.bonds[0], s.q[0], s.q_sqrt_nb[0]);
      txt << buf;
    }
    const obs::BondOrderSummary sum = b.summary();
    j["cutoff"] = a.cutoff;
    j["series"] = series;
    j["Q6"] = {{"mean", num(sum.q[0].mean)}, {"error", num(sum.q[0].error)}};
    j["Q6_sqrtNb"] = {{"mean", num(sum.q_sqrt_nb[0].mean)}, {"error", num(sum.q_sqrt_nb[0].error)}};
    std::snprintf(buf, sizeof buf, "# mean Q6 = %.5f +- %.2g, Q6 sqrt(N_b) = %.4f +- %.2g (cutoff %.3g sigma)\n",
                  sum.q[0].mean, sum.q[0].error, sum.q_sqrt_nb[0].mean, sum.q_sqrt_nb[0].error, a.cutoff);
    txt << buf;
  } else if (a.observable == "msd") {
    if (frames.size() < 8) throw std::runtime_error("msd needs at least 8 equally spaced frames");
    obs::MsdOptions o;
    o.max_lag = a.max_lag > 0 ? a.max_lag : std::max<std::size_t>(4, frames.size() / 4);
    o.origin_stride = 1;
    o.block_count = std::clamp<std::size_t>(frames.size() / 8, 4, obs::BlockAverager::kDefaultBlocks);
    // Between walls the tracers are the grains of the central slab (seed Sec. IV A), tagged
    // afresh at every origin; z does not unwrap there.
    const double slab = a.tracer_slab >= 0.0 ? a.tracer_slab : (first.box.bounded ? 0.1 : 0.0);
    const double lz = first.box.length[core::kGradient];
    if (slab > 0.0) {
      o.tag_z_lo = -slab * lz;
      o.tag_z_hi = slab * lz;
      j["tracer_slab"] = slab;
      std::snprintf(buf, sizeof buf, "# tracers: |Z*| < %.3g at each origin\n", slab);
      txt << buf;
    }
    obs::MsdObserver m(o);
    for (auto f : frames) m.add(traj.frame(f));
    const obs::MsdCurve c = m.curve();
    const obs::DiffusionFit fz = m.fit(obs::MsdComponent::kZ);
    j["lag_time"] = c.lag_time;
    j["msd_x"] = estimates(c.msd[0]);
    j["msd_y"] = estimates(c.msd[1]);
    j["msd_z"] = estimates(c.msd[2]);
    j["nonaffine_x"] = estimates(c.nonaffine_x);
    j["D_star_z"] = {{"found", fz.found}, {"value", num(fz.diffusion)}, {"fit_error", num(fz.fit_error)},
                     {"block_error", num(fz.block_error)},
                     {"block_error_converged", fz.block_error_converged}, {"t_start", fz.t_start}, {"t_end", fz.t_end}};
    txt << "#      lag*     <dx_na^2>      <dy^2>      <dz^2>\n";
    for (std::size_t l = 0; l < c.lag_time.size(); ++l) {
      std::snprintf(buf, sizeof buf, "%11.4f %13.5g %11.5g %11.5g\n", c.lag_time[l], c.nonaffine_x[l].mean,
                    c.msd[1][l].mean, c.msd[2][l].mean);
      txt << buf;
    }
    if (fz.found)
      std::snprintf(buf, sizeof buf, "# D_z* = %.5g +- %.2g (Einstein fit over t* in [%.3g, %.3g])\n", fz.diffusion,
                    std::isfinite(fz.block_error) ? fz.block_error : fz.fit_error, fz.t_start, fz.t_end);
    else
      std::snprintf(buf, sizeof buf, "# D_z*: no diffusive window (frames too sparse or too few)\n");
    txt << buf;
  } else if (a.observable == "mixing") {
    obs::MixingOptions o;
    o.grid = obs::LayerGrid::from_box(first.box, a.layers);
    o.geometry = first.box.bounded ? obs::MixingGeometry::kNoFluxWalls : obs::MixingGeometry::kPeriodic;
    obs::MixingObserver mx(o);
    for (auto f : frames) mx.add(traj.frame(f));
    const obs::MixingSeries& s = mx.series();
    j["z"] = s.z;
    j["t"] = s.t;
    j["a1"] = s.a1;
    j["fraction"] = s.fraction;
    txt << "#        t*        A1\n";
    for (std::size_t k = 0; k < s.t.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%11.4f %9.5f\n", s.t[k], s.a1[k]);
      txt << buf;
    }
    try {
      const double noise = 1.0 / std::sqrt(2.0 * static_cast<double>(first.size()));
      const obs::MixingDecayFit fit = obs::fit_mixing_decay_auto(
          s.t, s.a1, first.box.length[core::kGradient], 1.0, o.geometry, noise);
      j["D_star"] = {{"value", fit.diffusion}, {"error", fit.diffusion_error}, {"t_lo", fit.t_lo}, {"t_hi", fit.t_hi}};
      std::snprintf(buf, sizeof buf, "# mixing D* = %.5g +- %.2g from ln A1 over t* in [%.3g, %.3g]\n",
                    fit.diffusion, fit.diffusion_error, fit.t_lo, fit.t_hi);
      txt << buf;
    } catch (const std::exception& e) {
      txt << "# mixing fit: " << e.what() << "\n";
    }
  } else if (a.observable == "sk") {
    obs::StructureFactorOptions o;
    o.m_max = a.modes;
    o.block_count = std::min<std::size_t>(obs::BlockAverager::kDefaultBlocks, std::max<std::size_t>(2, frames.size() / 2));
    obs::StructureFactorObserver sk(o);
    for (auto f : frames) sk.add(traj.frame(f));
    const obs::StructureFactorResult r = sk.result();
    j["k"] = r.k;
    j["S"] = estimates(r.s);
    txt << "#   k_z sigma        S(k_z)     error\n";
    for (std::size_t m = 0; m < r.k.size(); ++m) {
      std::snprintf(buf, sizeof buf, "%12.5f %13.5g %9.2g\n", r.k[m], r.s[m].mean, r.s[m].error);
      txt << buf;
    }
  } else {
    throw std::runtime_error("unknown observable '" + a.observable +
                             "' (profiles | pdf | q6 | msd | mixing | sk; free_times is on-line only)");
  }
  return output(j, txt.str());
}

}  // namespace granular::compare
