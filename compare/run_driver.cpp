#include "compare/run_driver.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "compare/progress.hpp"
#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/core/interrupt.hpp"
#include "sim/core/observables/basic_observables.hpp"
#include "sim/core/observables/block_averager.hpp"
#include "sim/core/observables/stick_slip.hpp"
#include "sim/core/observables/wall_stress.hpp"
#include "sim/core/walls.hpp"
#include "sim/core/state_check.hpp"
#include "sim/dem/make_engine.hpp"
#include "sim/edmd/engine.hpp"
#include "sim/io/atomic_file.hpp"
#include "sim/io/checkpoint.hpp"
#include "sim/io/handover.hpp"
#include "sim/io/h5md_writer.hpp"
#include "sim/io/scene_file.hpp"

namespace granular::compare {
namespace {

/// A progress or warning line: to opt.message_sink when set (the Python module), else stderr.
template <class... A>
void say(const RunOptions& opt, const char* format, A... args) {
  char buf[2048];
  std::snprintf(buf, sizeof buf, format, args...);
  if (opt.message_sink)
    opt.message_sink(buf);
  else
    std::fputs(buf, stderr);
}


namespace fs = std::filesystem;

extern "C" void on_interrupt(int /*signal*/) { core::request_interrupt(); }

/// Means and standard errors of the summary's sampled series, by blocking analysis
/// (core::observables::blocking); keeps, per key, the effective number of independent samples
/// and whether the analysis reached a plateau, for summary.json's "error_analysis" block.
class SummaryErrors {
 public:
  /// {mean, error} as JSON: no sample gives nulls, one sample no error (null).
  std::pair<nlohmann::json, nlohmann::json> operator()(const std::string& key,
                                                       const std::vector<double>& x) {
    if (x.empty()) return {nullptr, nullptr};
    if (x.size() < 2) return {x.front(), nullptr};
    const core::observables::Blocking b = core::observables::blocking(x);
    const core::observables::BlockingLevel& lv = b.levels[b.level];
    nlohmann::json e;
    e["effective_samples"] =
        b.error > 0.0 ? nlohmann::json(b.variance / (b.error * b.error)) : nlohmann::json(nullptr);
    e["samples"] = x.size();
    e["block_samples"] = lv.block_length;
    e["blocks"] = lv.blocks;
    e["converged"] = b.converged;
    table_[key] = e;
    if (!b.converged) unconverged_.push_back(key);
    return {b.mean, b.error};
  }

  [[nodiscard]] nlohmann::json json() const {
    nlohmann::json j;
    j["method"] =
        "blocking analysis (Flyvbjerg & Petersen 1989) with the level chosen by Jonsson's test "
        "(Phys. Rev. E 98, 043304, 2018; chi-square 99 %); converged = the chosen level has at "
        "least " + std::to_string(core::observables::kPlateauBlocks) + " blocks";
    j["quantities"] = table_;
    j["unconverged"] = unconverged_;
    return j;
  }

  /// A warning on stderr naming the quantities whose blocking analysis found no plateau.
  void warn(const RunOptions& opt) const {
    if (unconverged_.empty()) return;
    std::string list;
    for (std::size_t k = 0; k < unconverged_.size() && k < 6; ++k)
      list += (k ? ", " : "") + unconverged_[k];
    if (unconverged_.size() > 6) list += ", ...";
    say(opt,
                 "[granular] warning: the run is too short for the errors of %s: their blocking "
                 "analysis keeps fewer than %zu blocks of a correlation length, so the errors "
                 "are uncertain and likely too small; lengthen run.duration\n",
                 list.c_str(), core::observables::kPlateauBlocks);
  }

 private:
  nlohmann::json table_ = nlohmann::json::object();
  std::vector<std::string> unconverged_;
};

std::string gib(double bytes) {
  std::ostringstream s;
  s.precision(3);
  s << bytes / (1024.0 * 1024.0 * 1024.0) << " GiB";
  return s.str();
}

/// The run driver's own place in a checkpoint (accumulators "driver.*"): where the sample
/// schedule stands and what the earlier segments of the run cost.
struct DriverState {
  std::int64_t next_sample = -1;  ///< index of the sample being advanced to (-1: from time)
  std::int64_t production_collisions_start = -1;
  double wall_time_s = 0.0;  ///< loop wall time of all earlier segments
  double init_wall_time_s = 0.0;
  std::int64_t segments = 0;     ///< segments before this one (0 for a new run)
  double sample_interval = 0.0;  ///< reduced sample interval of next_sample (0: unknown)
};

constexpr const char* kDriverKeys[] = {"driver.next_sample", "driver.production_collisions_start",
                                       "driver.wall_time_s", "driver.init_wall_time_s",
                                       "driver.segments",    "driver.sample_interval"};

DriverState driver_state_of(const io::CheckpointData& ck) {
  DriverState d;
  auto get = [&](const char* key, double fallback) {
    const auto it = ck.accumulators.find(key);
    return it == ck.accumulators.end() || it->second.size() != 1 ? fallback : it->second[0];
  };
  d.next_sample = static_cast<std::int64_t>(get(kDriverKeys[0], -1.0));
  d.production_collisions_start = static_cast<std::int64_t>(get(kDriverKeys[1], -1.0));
  d.wall_time_s = get(kDriverKeys[2], 0.0);
  d.init_wall_time_s = get(kDriverKeys[3], 0.0);
  d.segments = static_cast<std::int64_t>(get(kDriverKeys[4], 1.0));
  d.sample_interval = get(kDriverKeys[5], 0.0);
  return d;
}

/// The files a run writes into its output directory.
bool is_run_output(const std::string& name) {
  return name == "summary.json" || name == "checkpoint.h5" || name.rfind("trajectory", 0) == 0 ||
         name.rfind("observables", 0) == 0;
}

/// Prepares out_dir: removes stale temporary files of an earlier, killed run and refuses a
/// directory that already holds files, unless the run continues the checkpoint in that very
/// directory (its files are then the run's own) or `force` is given.
void prepare_output_dir(const RunOptions& opt, const std::string& trajectory_name,
                        const std::string& observables_name) {
  if (opt.out_dir.empty()) return;
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec || !fs::is_directory(opt.out_dir))
    throw std::runtime_error("cannot create output directory '" + opt.out_dir +
                             "': " + (ec ? ec.message() : "not a directory"));
  io::remove_stale_temp_files(opt.out_dir);
  bool continues_here = false;
  if (!opt.resume_from.empty()) {
    const fs::path ck_dir = fs::absolute(opt.resume_from).parent_path();
    continues_here = fs::equivalent(ck_dir, fs::absolute(opt.out_dir), ec);
  }
  std::vector<std::string> present;
  for (const auto& entry : fs::directory_iterator(opt.out_dir)) {
    const std::string name = entry.path().filename().string();
    if (continues_here && is_run_output(name) && name != trajectory_name &&
        name != observables_name)
      continue;
    present.push_back(name);
  }
  if (present.empty() || opt.force) return;
  std::sort(present.begin(), present.end());
  std::string list;
  for (std::size_t k = 0; k < present.size() && k < 4; ++k) list += (k ? ", " : "") + present[k];
  if (present.size() > 4) list += ", ...";
  throw std::runtime_error("output directory '" + opt.out_dir + "' already holds " + list +
                           "; choose another --out, or give --force to replace its files");
}

/// The bounded-shear block of summary.json: the geometry, each wall's mean stress with
/// block-averaged standard errors and its effective friction, and the energy budget.
nlohmann::json walls_summary(const core::Scene& scene, const core::ParticleState& st,
                             const core::observables::WallStress& ws, SummaryErrors& errors) {
  const std::vector<core::Wall> walls = core::make_walls(scene);
  nlohmann::json j;
  j["gap_sigma"] = st.box.length[2];
  j["area_sigma2"] = st.box.length[0] * st.box.length[1];
  j["solid_fraction_with_walls"] = core::bounded_solid_fraction(st.size(), walls, st.box.length);
  j["bin_star"] = ws.bin();
  j["bins"] = ws.closed_bins();
  // The error analysis names each quantity by its path in summary.json (walls.top.P_zz_star).
  auto est = [&](const std::string& path, const std::string& series) {
    return errors("walls." + path, ws.series().at(series));
  };
  for (std::size_t w = 0; w < 2; ++w) {
    const std::string name = w == 0 ? "bottom" : "top";
    nlohmann::json b;
    b["sites"] = walls[w].sites.size();
    b["velocity_star"] = walls[w].velocity_x;
    for (const char* a : {"x", "y", "z"}) {
      const std::string k = std::string("P_") + a + "z";
      auto [m, e] = est(name + "." + k + "_star", k + "_" + name);
      b[k + "_star"] = m;
      b[k + "_star_err"] = e;
    }
    double sum = 0.0;
    for (double c : ws.series().at("collisions_" + name)) sum += c;
    b["collisions"] = sum;
    // mu_eff = -P_xz/P_zz; its error by propagation from the two block errors (the two
    // series are positively correlated, so this over- rather than underestimates it).
    if (b["P_zz_star"].is_number() && b["P_xz_star"].is_number() &&
        b["P_zz_star"].get<double>() != 0.0) {
      const double pz = b["P_zz_star"], px = b["P_xz_star"];
      const double mu = -px / pz;
      b["friction"] = mu;
      if (b["P_zz_star_err"].is_number() && b["P_xz_star_err"].is_number()) {
        const double ez = b["P_zz_star_err"], ex = b["P_xz_star_err"];
        b["friction_err"] = std::abs(mu) * std::hypot(px != 0.0 ? ex / px : 0.0, ez / pz);
      }
    }
    if (w == 1 && ws.series().count("spring_star")) {
      // The loaded top wall: its mean spring stress (balances -P_xz on average), height and
      // speed; the stick-slip phases of its spring force.
      for (const char* k : {"spring_star", "top_z", "top_vx"}) {
        auto [m, e] = est(std::string("top.") + k, k);
        b[k] = m;
        b[std::string(k) + "_err"] = e;
      }
      // Stick (the spring force rising at K V0) and slip (it drops) phases, from the binned
      // spring stress; times in time units (strain), drops in P* units.
      const double k_v0 = core::spring_stress_rate(scene);
      const auto& tt = ws.series().at("t");
      const auto& fs = ws.series().at("spring_star");
      if (tt.size() >= 3 && k_v0 > 0.0) {
        const auto ph = core::observables::stick_slip_phases(tt, fs, k_v0);
        nlohmann::json ss;
        ss["slips"] = ph.slips;
        ss["slip_rate_star"] = ph.slip_rate;
        ss["stick_fraction"] = ph.stick_fraction;
        ss["mean_stick_duration_star"] = ph.mean_stick_duration;
        ss["mean_slip_duration_star"] = ph.mean_slip_duration;
        ss["mean_drop_star"] = ph.mean_drop;
        ss["max_drop_star"] = ph.max_drop;
        ss["loading_rate_star"] = k_v0;
        ss["slip_start_star"] = ph.slip_start;
        ss["slip_drop_star"] = ph.drop;
        b["stick_slip"] = ss;
      }
    }
    j[name] = b;
  }
  for (const char* k : {"power_in", "dissipation"}) {
    auto [m, e] = est(std::string(k) + "_star", k);
    j[std::string(k) + "_star"] = m;
    j[std::string(k) + "_star_err"] = e;
  }
  return j;
}

}  // namespace

void install_interrupt_handler() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

std::unique_ptr<core::Engine> make_engine(const core::Scene& scene) {
  switch (scene.engine) {
    case core::EngineKind::kEdmd:
      return edmd::make_engine(scene);
    case core::EngineKind::kDem:
      return dem::make_engine(scene, scene.seed);
  }
  throw core::SceneError("engine", "?", "unknown engine");
}

std::unique_ptr<core::Engine> make_engine(const core::Scene& scene, const core::ParticleState& s) {
  switch (scene.engine) {
    case core::EngineKind::kEdmd:
      return edmd::make_engine(scene, s);
    case core::EngineKind::kDem:
      return dem::make_engine(scene, s);
  }
  throw core::SceneError("engine", "?", "unknown engine");
}

void check_resume_overrides(const std::vector<io::Override>& overrides) {
  static const char* kAllowed[] = {"run.duration",
                                   "run.duration_strain",
                                   "run.equilibration",
                                   "run.equilibration_strain",
                                   "run.max_events",
                                   "run.collisions_per_particle",
                                   "output.sample_interval",
                                   "output.sample_interval_strain",
                                   "output.snapshot_interval",
                                   "output.snapshot_interval_strain",
                                   "output.checkpoint_interval",
                                   "output.checkpoint_interval_strain",
                                   "output.progress_interval",
                                   "output.blocks"};
  for (const auto& [key, value] : overrides) {
    const bool ok = std::any_of(std::begin(kAllowed), std::end(kAllowed),
                                [&](const char* a) { return key == a; });
    if (!ok)
      throw core::SceneError(key, value,
                             "cannot change on --resume (the checkpoint fixes the physics, the "
                             "particles and the seed); only run.* lengths and output.* cadence "
                             "may change");
  }
}

double estimate_run_cost(const core::Scene& scene) {
  const double phi = scene.particles.solid_fraction;
  const double g0 = (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3);
  const core::UnitSystem u = core::reduced_units(scene);
  return static_cast<double>(scene.particles.count) * (scene.run.equilibration + scene.run.duration) / u.time *
         phi * g0;
}

std::size_t estimate_run_memory(const core::Scene& scene) {
  const core::UnitSystem u = core::reduced_units(scene);
  const core::Vec3 L = scene.box_lengths() / u.length;
  const auto n = static_cast<double>(scene.particles.count);
  double cells[3];
  for (int d = 0; d < 3; ++d) cells[d] = std::max(1.0, std::floor(L[d]));
  double bytes = 0.0;
  if (scene.engine == core::EngineKind::kEdmd) {
    const core::Int3 nc = edmd::grid_cells(L, static_cast<std::size_t>(scene.particles.count));
    for (int d = 0; d < 3; ++d) cells[d] = std::max(1.0, static_cast<double>(nc[d]));
    // Measured peak of a whole run (benchmarks/README.md): 287 resident B/particle at N = 1e6
    // for smooth spheres (code and libraries included); rough spheres keep 48 B/particle more
    // (spins), and checkpoints and frames go to disk in blocks. 500 B/particle leaves a
    // margin. Cell store: one row per (y, z) cell and chunk of 32 x cells, at least 2 slots of
    // 64 B each (and a tenth more in reserve) plus 16-bit starts and the row's base and size.
    const double rows = cells[1] * cells[2] * std::ceil(cells[0] / 32.0);
    const double cell_store =
        rows * (2.2 * 64.0 + 2.0 * 33.0 + 12.0) + 4.0 * 3.0 * (cells[0] + 1.0);
    bytes = n * 500.0 + 2.0 * cell_store;
  } else {
    // DEM: state and integrator buffers (up to 9 copies of the 9N state for Dormand-Prince),
    // neighbour lists with contact history (about 20 partners of 40 B), the cell grid.
    bytes = n * (9.0 * 72.0 + 20.0 * 40.0 + 400.0) + cells[0] * cells[1] * cells[2] * 8.0;
  }
  return static_cast<std::size_t>(std::min(bytes, 1e19));
}

std::size_t available_memory() {
  double avail = 0.0;
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double value = 0.0;
  std::string unit;
  while (meminfo >> key >> value >> unit)
    if (key == "MemAvailable:") avail = value * 1024.0;
  for (const char* path :
       {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream f(path);
    double limit = 0.0;
    if (f >> limit && limit > 0.0) avail = avail > 0.0 ? std::min(avail, limit) : limit;
  }
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
    const auto limit = static_cast<double>(as.rlim_cur);
    avail = avail > 0.0 ? std::min(avail, limit) : limit;
  }
  return avail > 0.0 ? static_cast<std::size_t>(avail) : static_cast<std::size_t>(-1);
}

RunResult run_scene(const core::Scene& scene, const RunOptions& opt) {
  const core::UnitSystem units = core::reduced_units(scene);
  const auto n = static_cast<double>(scene.particles.count);
  const double t_eq = scene.run.equilibration / units.time;
  const double t_prod = scene.run.duration / units.time;
  const double t_end = t_prod > 0.0 ? t_eq + t_prod : core::kNever;
  const double dt_sample = core::sample_interval(scene);
  auto every = [&](double interval) -> std::int64_t {  // in samples; 0 = never
    if (interval <= 0.0) return 0;
    return std::max<std::int64_t>(1, std::llround(interval / units.time / dt_sample));
  };
  const std::int64_t snapshot_every = every(scene.output.snapshot_interval);
  const std::int64_t checkpoint_every = every(scene.output.checkpoint_interval);

  // ---- checks before anything is written ---------------------------------------------------
  const std::size_t need = estimate_run_memory(scene);
  const std::size_t have = available_memory();
  if (need > have)
    throw std::runtime_error("the scene needs about " + gib(static_cast<double>(need)) +
                             " of memory (N = " + std::to_string(scene.particles.count) +
                             ", engine and cell grid), more than the " +
                             gib(static_cast<double>(have)) + " available");

  io::CheckpointData ck;
  DriverState prev;
  // A run from another run's state (initial.from): read and checked before anything is written.
  core::ParticleState handed_over;
  if (opt.resume_from.empty() && !scene.initial.from.empty())
    handed_over = io::handover_state(scene, scene.initial.from);
  if (!opt.resume_from.empty()) {
    ck = io::read_checkpoint(opt.resume_from);
    const std::string want = scene.engine == core::EngineKind::kDem ? "dem" : "edmd";
    if (ck.engine != want)
      throw std::runtime_error("checkpoint '" + opt.resume_from + "' was written by engine '" +
                               ck.engine + "', the scene asks for '" + want + "'");
    try {
      core::StateCheckOptions check;
      check.species_count = std::max<std::size_t>(1, scene.particles.species.size());
      check.hard_spheres = scene.engine == core::EngineKind::kEdmd;  // DEM spheres overlap
      core::check_state(ck.state, check);
    } catch (const core::SimulationError& e) {
      throw std::runtime_error("checkpoint '" + opt.resume_from + "': " + e.what());
    }
    std::size_t series_length = 0;
    std::string series_first;
    for (const auto& [k, v] : ck.accumulators) {
      if (k.rfind("basic.", 0) != 0) continue;
      if (series_first.empty()) {
        series_first = k;
        series_length = v.size();
      } else if (v.size() != series_length) {
        throw std::runtime_error("checkpoint '" + opt.resume_from + "': accumulator '" + k +
                                 "' holds " + std::to_string(v.size()) + " samples, '" +
                                 series_first + "' " + std::to_string(series_length));
      }
    }
    if (ck.state.size() != static_cast<std::size_t>(scene.particles.count))
      throw std::runtime_error("checkpoint '" + opt.resume_from + "' holds " +
                               std::to_string(ck.state.size()) + " particles, the scene " +
                               std::to_string(scene.particles.count));
    if (t_end <= ck.state.time)
      throw std::runtime_error(
          "the run ends at t* = " + core::format_value(t_end) +
          ", not after the checkpoint's t* = " + core::format_value(ck.state.time) +
          "; extend it, e.g. --set run.duration_strain=" +
          core::format_value(std::ceil(2.0 * ck.state.time - t_eq)));
    if (ck.code_version != opt.code_version)
      say(opt,
                   "[granular] warning: checkpoint '%s' was written by code version %s, this is "
                   "%s: the continuation is bit for bit only on the same build\n",
                   opt.resume_from.c_str(), ck.code_version.c_str(), opt.code_version.c_str());
    prev = driver_state_of(ck);
  }
  const std::int64_t segment = prev.segments + 1;
  const std::string part = segment == 1 ? "" : "_part" + std::to_string(segment);
  const std::string trajectory_name = "trajectory" + part + ".h5";
  const std::string observables_name = "observables" + part + ".h5";
  prepare_output_dir(opt, trajectory_name, observables_name);
  const std::string ck_path = opt.out_dir.empty() ? "" : opt.out_dir + "/checkpoint.h5";

  // ---- engine ------------------------------------------------------------------------------
  const auto t_init = Clock::now();
  std::unique_ptr<core::Engine> engine;
  core::observables::BasicObservables basic(scene.particles.kappa);
  // Between walls: the wall-stress signal in bins from the start of production.
  std::unique_ptr<core::observables::WallStress> wall_stress;
  if (scene.bounded()) {
    const core::Vec3 L = scene.box_lengths() / units.length;
    const double bin = scene.output.wall_stress_interval > 0.0
                           ? scene.output.wall_stress_interval / units.time
                           : dt_sample;
    wall_stress = std::make_unique<core::observables::WallStress>(
        bin, L[0] * L[1], t_eq, std::get<core::Walls>(scene.boundary).top_loaded());
  }
  std::int64_t sample_index = 0;
  std::int64_t production_collisions_start = -1;
  if (!opt.resume_from.empty()) {
    engine = make_engine(scene, ck.state);
    engine->restore(ck.state, ck.extra);
    std::map<std::string, std::vector<double>> series;
    for (auto& [k, v] : ck.accumulators)
      if (k.rfind("basic.", 0) == 0) series[k.substr(6)] = v;
    basic.restore(std::move(series), ck.state.time);
    if (const auto it = ck.accumulators.find("basic_interval"); it != ck.accumulators.end())
      basic.restore_interval(it->second);
    if (wall_stress) {
      std::map<std::string, std::vector<double>> ws;
      for (auto& [k, v] : ck.accumulators)
        if (k.rfind("wall_stress.", 0) == 0) ws[k.substr(12)] = v;
      const auto it = ck.accumulators.find("wall_stress_open");
      if (it == ck.accumulators.end())
        throw std::runtime_error("checkpoint '" + opt.resume_from +
                                 "' lacks the wall-stress accumulators of a bounded run");
      wall_stress->restore(std::move(ws), it->second);
    }
    // The sample being advanced to when the checkpoint was written (an interrupt can stop a
    // run between two samples); checkpoints without it were written at a sample.
    // With another sample interval (output.* may change on a resume) the schedule restarts at
    // the first new sample after the checkpoint.
    if (prev.next_sample >= 1 && prev.sample_interval == dt_sample) {
      sample_index = prev.next_sample - 1;
    } else if (prev.next_sample >= 1) {
      sample_index = static_cast<std::int64_t>(std::floor(ck.state.time / dt_sample + 1e-9));
    } else {
      sample_index = std::llround(ck.state.time / dt_sample);
    }
    production_collisions_start = prev.production_collisions_start;
    ck = io::CheckpointData{};  // release the checkpoint's copy of the state
  } else if (!scene.initial.from.empty()) {
    engine = make_engine(scene, handed_over);
    handed_over = core::ParticleState{};
  } else {
    engine = make_engine(scene);
  }
  const double init_wall = seconds_since(t_init);
  engine->add_observer(&basic);
  if (wall_stress) engine->add_observer(wall_stress.get());
  for (core::Observer* o : opt.observers) engine->add_observer(o);
  // Bins already in an earlier segment's trajectory file.
  std::size_t bins_written = wall_stress ? wall_stress->closed_bins() : 0;

  std::unique_ptr<io::H5mdWriter> writer;
  if (!opt.out_dir.empty()) {
    io::H5mdHeader h;
    h.scene_toml = scene.source_text;
    h.code_version = opt.code_version;
    h.engine = engine->name();
    h.units = units;
    h.seed = scene.seed;
    h.author = "granular run";
    io::H5mdOptions h5_options;
    h5_options.observables_path = opt.out_dir + "/" + observables_name;
    writer = std::make_unique<io::H5mdWriter>(opt.out_dir + "/" + trajectory_name, h, "all",
                                              h5_options);
  }

  const auto t_loop = Clock::now();
  // Writes the checkpoint of the engine as it stands: at a sample, or between two samples after
  // a stop request (the engine's restart data continues exactly from either).
  auto write_checkpoint = [&](std::int64_t next_sample) {
    if (ck_path.empty()) return;
    std::map<std::string, std::vector<double>> acc;
    for (const auto& [k, v] : basic.series()) acc["basic." + k] = v;
    acc["basic_interval"] = basic.interval_state();
    if (wall_stress) {
      for (const auto& [k, v] : wall_stress->series()) acc["wall_stress." + k] = v;
      acc["wall_stress_open"] = wall_stress->open_bin_state();
    }
    acc[kDriverKeys[0]] = {static_cast<double>(next_sample)};
    acc[kDriverKeys[1]] = {static_cast<double>(production_collisions_start)};
    acc[kDriverKeys[2]] = {prev.wall_time_s + seconds_since(t_loop)};
    acc[kDriverKeys[3]] = {prev.init_wall_time_s + init_wall};
    acc[kDriverKeys[4]] = {static_cast<double>(segment)};
    acc[kDriverKeys[5]] = {dt_sample};
    // The state and the engine's arrays go to the file by reference (no copy of the run).
    const io::CheckpointSource out{engine->state(),
                                   [&](core::RestartSink& sink) { engine->write_restart(sink); },
                                   engine->counters(),
                                   engine->name(),
                                   scene.source_text,
                                   opt.code_version,
                                   {},
                                   acc};
    io::write_checkpoint(ck_path, out);
  };

  auto t_progress = t_loop;
  const core::EngineCounters c0 = engine->counters();
  const double t_start = engine->time();
  bool interrupted = false;
  double time_now = engine->time();
  std::int64_t next_sample = sample_index + 1;
  // The steady-state speed: counters and wall time at this segment's first production sample
  // (the segment's start when it resumed in production).
  bool in_production = time_now >= t_eq - 1e-12 * std::max(1.0, t_eq);
  core::EngineCounters c_prod = c0;
  double wall_prod = 0.0;
  while (true) {
    if (time_now >= t_end - 1e-12 * std::max(1.0, t_end)) break;
    const core::EngineCounters c = engine->counters();
    if (scene.run.max_events > 0 && c.events >= scene.run.max_events) break;
    if (scene.run.collisions_per_particle > 0.0 && production_collisions_start >= 0 &&
        2.0 * static_cast<double>(c.collisions - production_collisions_start) / n >=
            scene.run.collisions_per_particle)
      break;
    if (core::interrupt_requested()) {
      interrupted = true;
      break;
    }
    next_sample = sample_index + 1;
    const double t_target = std::min(static_cast<double>(next_sample) * dt_sample, t_end);
    engine->advance_to(t_target);
    time_now = engine->time();
    if (time_now < t_target) {  // stopped between two samples by a stop request
      interrupted = true;
      break;
    }
    sample_index = next_sample;
    ++next_sample;
    const bool production = time_now >= t_eq - 1e-12 * std::max(1.0, t_eq);
    const core::EngineCounters cs = engine->counters();
    if (production && production_collisions_start < 0) production_collisions_start = cs.collisions;
    if (production && !in_production) {
      in_production = true;
      c_prod = cs;
      wall_prod = seconds_since(t_loop);
    }
    const core::ParticleState& st = engine->state();
    const core::Sample sample{st, cs.events, cs.collisions, production};
    if (engine->name() == "dem") {
      basic.set_contact_virial(engine->contact_virial());
      basic.set_contact_number(engine->contact_number());
    }
    basic.on_sample(sample);
    for (core::Observer* o : opt.observers) o->on_sample(sample);
    if (wall_stress) {
      wall_stress->close_bins_until(time_now);
      if (writer) {
        const auto& ws = wall_stress->series();
        for (; bins_written < wall_stress->closed_bins(); ++bins_written) {
          const std::size_t k = bins_written;
          for (const char* w : {"bottom", "top"}) {
            const std::string sw(w);
            const core::Vec3 p(ws.at("P_xz_" + sw)[k], ws.at("P_yz_" + sw)[k],
                               ws.at("P_zz_" + sw)[k]);
            writer->write_observable("wall_" + sw + "/P_star_az", cs.events, ws.at("t")[k], p);
          }
          writer->write_observable("walls/power_in_star", cs.events, ws.at("t")[k],
                                   ws.at("power_in")[k]);
          writer->write_observable("walls/dissipation_star", cs.events, ws.at("t")[k],
                                   ws.at("dissipation")[k]);
          if (ws.count("spring_star")) {  // the loaded, spring-driven top wall
            writer->write_observable("wall_top/position", cs.events, ws.at("t")[k],
                                     core::Vec3(ws.at("top_x")[k], 0.0, ws.at("top_z")[k]));
            writer->write_observable("wall_top/velocity", cs.events, ws.at("t")[k],
                                     core::Vec3(ws.at("top_vx")[k], 0.0, ws.at("top_vz")[k]));
            writer->write_observable("wall_top/spring_star", cs.events, ws.at("t")[k],
                                     ws.at("spring_star")[k]);
          }
        }
      }
    }
    if (writer && production) {
      if (snapshot_every > 0 && sample_index % snapshot_every == 0) writer->write_frame(sample);
      if (!basic.series().empty() && basic.series().count("T")) {
        writer->write_observable("T_star", cs.events, time_now, basic.last("T"));
        writer->write_observable("T_star_rot", cs.events, time_now, basic.last("T_rot"));
        core::Mat3 p;
        static const char* kP[9] = {"P_xx", "P_xy", "P_xz", "P_yx", "P_yy",
                                    "P_yz", "P_zx", "P_zy", "P_zz"};
        for (int k = 0; k < 9; ++k) p(k / 3, k % 3) = basic.last(kP[k]);
        writer->write_observable("P_star", cs.events, time_now, p);
      }
    }
    if (checkpoint_every > 0 && sample_index % checkpoint_every == 0) write_checkpoint(next_sample);
    if (!opt.quiet && seconds_since(t_progress) >= scene.output.progress_interval_s) {
      t_progress = Clock::now();
      const double wall = seconds_since(t_loop);
      const double ev_rate = static_cast<double>(cs.events - c0.events) / wall;
      const double co_rate = static_cast<double>(cs.collisions - c0.collisions) / wall;
      const bool finite_end = std::isfinite(t_end) && t_end < core::kNever;
      const double frac = finite_end ? time_now / t_end : 0.0;
      // ETA from this segment's pace (a resumed run starts at t_start, not at 0).
      const double done = time_now - t_start;
      const double eta = finite_end && done > 0.0 ? wall * (t_end - time_now) / done : NAN;
      say(opt,
                   "[granular] t* %.3f/%.3f (%4.1f%%) %s | events/s %.3g | collisions/s %.3g | "
                   "T* %.4g | ETA %s\n",
                   time_now, t_end, 100.0 * frac, production ? "prod" : "equil", ev_rate, co_rate,
                   basic.last_temperature(), hms(eta).c_str());
    }
  }
  const double loop_wall = seconds_since(t_loop);
  write_checkpoint(next_sample);
  const core::ParticleState& final_state = engine->state();
  const core::EngineCounters cf = engine->counters();
  const core::Sample final_sample{final_state, cf.events, cf.collisions, true};
  for (core::Observer* o : opt.observers) o->on_finish(final_sample);
  if (writer) {
    writer->on_finish(final_sample);
    writer->close();  // a failed write is an error here, not in the destructor
    writer.reset();
  }

  // ---- summary ---------------------------------------------------------------------------
  nlohmann::json j;
  SummaryErrors errors;
  const auto& ser = basic.series();
  auto series = [&](const char* k) {
    auto it = ser.find(k);
    return it == ser.end() ? std::vector<double>{} : it->second;
  };
  // No production sample: no average (null, not 0); one sample: no error estimate (null).
  auto put = [&](const std::string& key, const char* name) {
    auto [mean, err] = errors(key, series(name));
    j[key] = mean;
    j[key + "_err"] = err;
  };
  if (series("T").size() < 2)
    say(opt,
                 "[granular] warning: %zu production samples: %s (lengthen run.duration or "
                 "shorten output.sample_interval)\n",
                 series("T").size(), series("T").empty() ? "no averages" : "no error estimates");
  j["code_version"] = opt.code_version;
  j["engine"] = engine->name();
  j["n_particles"] = scene.particles.count;
  j["solid_fraction"] = scene.particles.solid_fraction;
  // Counters and wall times cover the whole run (all segments, like the averages); the
  // segment_* keys and the rates describe this segment alone.
  j["segments"] = segment;
  j["events"] = cf.events;
  j["collisions"] = cf.collisions;
  j["cell_crossings"] = cf.cell_crossings;
  j["wall_collisions"] = cf.wall_collisions;
  j["invalid_events"] = cf.invalid_events;
  j["regularised_collisions"] = cf.regularised;
  j["rapid_collisions"] = cf.rapid;
  j["steps"] = cf.steps;
  j["force_evaluations"] = cf.force_evaluations;
  j["segment_events"] = cf.events - c0.events;
  j["segment_collisions"] = cf.collisions - c0.collisions;
  j["wall_time_s"] = prev.wall_time_s + loop_wall;
  j["init_wall_time_s"] = prev.init_wall_time_s + init_wall;
  j["segment_wall_time_s"] = loop_wall;
  j["events_per_second"] = static_cast<double>(cf.events - c0.events) / loop_wall;
  j["collisions_per_second"] = static_cast<double>(cf.collisions - c0.collisions) / loop_wall;
  // The same for this segment's production window alone (the steady state, for benchmarks);
  // wall collisions count as collisions here.
  if (in_production && loop_wall > wall_prod) {
    const double w = loop_wall - wall_prod;
    j["production_wall_time_s"] = w;
    j["production_events_per_second"] = static_cast<double>(cf.events - c_prod.events) / w;
    j["production_collisions_per_second"] =
        static_cast<double>(cf.collisions + cf.wall_collisions - c_prod.collisions -
                            c_prod.wall_collisions) / w;
  }
  {
    // Rapid collisions by chance: in a Poisson process of rate nu per particle a fraction
    // nu w of the intervals between a particle's collisions falls below the window
    // w = kCollapseGap max(1, t). Real sheared runs match that (the free-time density is flat
    // down to 1e-13 of the window), so only an excess means inelastic collapse.
    const double t0 = std::max(0.0, t_start), t1 = std::max(t0, final_state.time);
    const double mean_window =
        edmd::kCollapseGap *
        (t1 <= 1.0 ? 1.0
         : t0 >= 1.0 ? 0.5 * (t0 + t1)
                     : ((1.0 - t0) + 0.5 * (t1 * t1 - 1.0)) / (t1 - t0));
    const double particle_collisions =
        2.0 * static_cast<double>(cf.collisions - c0.collisions) +
        static_cast<double>(cf.wall_collisions - c0.wall_collisions);
    const double nu = t1 > t0 ? particle_collisions / (n * (t1 - t0)) : 0.0;
    const double chance = particle_collisions * nu * mean_window;
    const auto rapid = static_cast<double>(cf.rapid - c0.rapid);
    j["segment_rapid_collisions"] = cf.rapid - c0.rapid;
    j["segment_rapid_collisions_chance"] = chance;
    if (rapid > chance + 4.0 * std::sqrt(chance) + 3.0)  // a warning, shown also with --quiet
      say(opt,
                   "[granular] warning: %lld collisions followed the particle's previous one "
                   "within 1e-10 max(1, t) time units, against %.3g expected by chance at this "
                   "collision rate: inelastic collapse; %s\n",
                   static_cast<long long>(cf.rapid - c0.rapid), chance,
                   scene.collapse.tc > 0.0
                       ? "inside the TC window they were elastic (collision.tc); near contacts of "
                         "a dense start also count here"
                       : "regularise with collision.tc (TC model)");
  }
  {
    // The TC window must stay below the flow's mean free time: a collision inside it is elastic,
    // so when most are, a sheared bed cannot cool and heats without bound (e.g. tc = 5 ms in
    // the Fig. 20 bed: the rms speed grew linearly to 250 sigma gamma_dot by t* = 2).
    const auto all = (cf.collisions + cf.wall_collisions) - (c0.collisions + c0.wall_collisions);
    const auto reg = cf.regularised - c0.regularised;
    if (all > 1000 && 2 * reg > all)
      say(opt,
                   "[granular] warning: %lld of %lld collisions fell inside the TC window "
                   "(collision.tc) and were elastic: tc exceeds the flow's mean free time, so the "
                   "grains cannot cool; shorten collision.tc\n",
                   static_cast<long long>(reg), static_cast<long long>(all));
  }
  j["time_star"] = final_state.time;
  j["production_time_star"] = std::max(0.0, final_state.time - t_eq);
  j["samples"] = series("T").size();
  j["interrupted"] = interrupted;
  put("T_star", "T");
  put("T_star_xx", "T_xx");
  put("T_star_yy", "T_yy");
  put("T_star_zz", "T_zz");
  put("T_star_rot", "T_rot");
  put("omega_y_star", "omega_y");
  put("mean_free_time_star", "mean_free_time");
  put("collision_rate_star", "collision_rate");
  if (!series("Z").empty()) put("contact_number", "Z");  // DEM: Z = 2 contacts / N
  nlohmann::json p = nlohmann::json::array(), pe = nlohmann::json::array();
  static const char* kAxes = "xyz";
  for (int a = 0; a < 3; ++a) {
    nlohmann::json row = nlohmann::json::array(), rowe = nlohmann::json::array();
    for (int b = 0; b < 3; ++b) {
      const std::string name = std::string("P_") + kAxes[a] + kAxes[b];
      auto [mean, err] = errors(std::string("P_star_") + kAxes[a] + kAxes[b], series(name.c_str()));
      row.push_back(mean);
      rowe.push_back(err);
    }
    p.push_back(row);
    pe.push_back(rowe);
  }
  j["P_star"] = p;
  j["P_star_err"] = pe;
  j["units"] = {{"length_m", units.length},
                {"mass_kg", units.mass},
                {"time_s", units.time},
                {"note",
                 "T* = theta/(sigma gamma_dot)^2, t* = t gamma_dot, "
                 "P* = P/(rho_p sigma^2 gamma_dot^2); axes x flow, y vorticity, z gradient"}};
  if (wall_stress) j["walls"] = walls_summary(scene, final_state, *wall_stress, errors);
  j["error_analysis"] = errors.json();
  errors.warn(opt);
  j["scene"] = scene.source_text;
  RunResult result;
  result.summary_json = j.dump(2);
  result.interrupted = interrupted;
  if (!opt.out_dir.empty())
    io::write_text_file_atomically(opt.out_dir + "/summary.json", result.summary_json + "\n");
  return result;
}

}  // namespace granular::compare
