#include "compare/run_driver.hpp"

#include <atomic>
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
#include "sim/core/observables/basic_observables.hpp"
#include "sim/core/observables/block_averager.hpp"
#include "sim/dem/make_engine.hpp"
#include "sim/edmd/engine.hpp"
#include "sim/io/checkpoint.hpp"
#include "sim/io/h5md_writer.hpp"
#include "sim/io/scene_file.hpp"

namespace granular::compare {
namespace {

// The one piece of process-wide state: a signal handler can only talk through a flag.
volatile std::sig_atomic_t g_interrupt_requested = 0;  // NOLINT

extern "C" void on_interrupt(int /*signal*/) { g_interrupt_requested = 1; }



/// Block-averaged mean and standard error of a sampled series (core::observables::block_estimate
/// with at most `blocks` blocks; a series too short for two blocks has no error estimate).
core::observables::Estimate steady_average(const std::vector<double>& series, int blocks) {
  if (series.size() < 2) return {series.empty() ? 0.0 : series.front(), 0.0};
  const std::size_t b = std::min<std::size_t>(static_cast<std::size_t>(blocks), series.size());
  return core::observables::block_estimate(series, b);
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

RunResult run_scene(const core::Scene& scene, const RunOptions& opt) {
  const core::UnitSystem units = core::reduced_units(scene);
  const auto n = static_cast<double>(scene.particles.count);
  const double t_eq = scene.run.equilibration / units.time;
  const double t_prod = scene.run.duration / units.time;
  const double t_end = t_prod > 0.0 ? t_eq + t_prod : core::kNever;
  double dt_sample = scene.output.sample_interval / units.time;
  if (dt_sample <= 0.0) {
    dt_sample = 0.1;
    if (t_prod > 0.0) dt_sample = std::min(dt_sample, t_prod / (10.0 * scene.output.block_count));
  }
  auto every = [&](double interval) -> std::int64_t {  // in samples; 0 = never
    if (interval <= 0.0) return 0;
    return std::max<std::int64_t>(1, std::llround(interval / units.time / dt_sample));
  };
  const std::int64_t snapshot_every = every(scene.output.snapshot_interval);
  const std::int64_t checkpoint_every = every(scene.output.checkpoint_interval);

  if (!opt.out_dir.empty()) std::filesystem::create_directories(opt.out_dir);
  const std::string ck_path = opt.out_dir.empty() ? "" : opt.out_dir + "/checkpoint.h5";

  const auto t_init = Clock::now();
  std::unique_ptr<core::Engine> engine;
  core::observables::BasicObservables basic(scene.particles.kappa);
  std::int64_t sample_index = 0;
  if (!opt.resume_from.empty()) {
    io::CheckpointData ck = io::read_checkpoint(opt.resume_from);
    if (ck.engine != (scene.engine == core::EngineKind::kDem ? "dem" : "edmd"))
      throw std::runtime_error("checkpoint '" + opt.resume_from + "' was written by engine '" +
                               ck.engine + "'");
    engine = make_engine(scene, ck.state);
    engine->restore(ck.state, ck.extra);
    std::map<std::string, std::vector<double>> series;
    for (auto& [k, v] : ck.accumulators)
      if (k.rfind("basic.", 0) == 0) series[k.substr(6)] = v;
    basic.restore(std::move(series), ck.state.time);
    sample_index = std::llround(ck.state.time / dt_sample);
  } else {
    engine = make_engine(scene);
  }
  const double init_wall = seconds_since(t_init);
  engine->add_observer(&basic);
  for (core::Observer* o : opt.observers) engine->add_observer(o);

  std::unique_ptr<io::H5mdWriter> writer;
  if (!opt.out_dir.empty()) {
    io::H5mdHeader h;
    h.scene_toml = scene.source_text;
    h.code_version = opt.code_version;
    h.engine = engine->name();
    h.units = units;
    h.seed = scene.seed;
    h.author = "granular run";
    writer = std::make_unique<io::H5mdWriter>(
        opt.out_dir + (opt.resume_from.empty() ? "/trajectory.h5" : "/trajectory_resumed.h5"), h);
  }

  auto write_checkpoint = [&](const core::ParticleState& st) {
    if (ck_path.empty()) return;
    io::CheckpointData ck;
    ck.state = st;
    ck.extra = engine->restart_extra();
    ck.counters = engine->counters();
    ck.engine = engine->name();
    ck.scene_toml = scene.source_text;
    ck.code_version = opt.code_version;
    for (const auto& [k, v] : basic.series()) ck.accumulators["basic." + k] = v;
    io::write_checkpoint(ck_path, ck);
  };

  const auto t_loop = Clock::now();
  auto t_progress = t_loop;
  const core::EngineCounters c0 = engine->counters();
  bool interrupted = false;
  std::int64_t production_collisions_start = -1;
  double time_now = engine->time();
  while (true) {
    if (time_now >= t_end - 1e-12 * std::max(1.0, t_end)) break;
    const core::EngineCounters c = engine->counters();
    if (scene.run.max_events > 0 && c.events >= scene.run.max_events) break;
    if (scene.run.collisions_per_particle > 0.0 && production_collisions_start >= 0 &&
        2.0 * static_cast<double>(c.collisions - production_collisions_start) / n >=
            scene.run.collisions_per_particle)
      break;
    if (g_interrupt_requested) {
      interrupted = true;
      break;
    }
    ++sample_index;
    const double t_target = std::min(static_cast<double>(sample_index) * dt_sample, t_end);
    engine->advance_to(t_target);
    time_now = engine->time();
    const bool production = time_now >= t_eq - 1e-12 * std::max(1.0, t_eq);
    const core::EngineCounters cs = engine->counters();
    if (production && production_collisions_start < 0) production_collisions_start = cs.collisions;
    const core::ParticleState& st = engine->state();
    const core::Sample sample{st, cs.events, cs.collisions, production};
    if (engine->name() == "dem") basic.set_contact_virial(engine->contact_virial());
    basic.on_sample(sample);
    for (core::Observer* o : opt.observers) o->on_sample(sample);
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
    if (checkpoint_every > 0 && sample_index % checkpoint_every == 0) {
      const core::ParticleState copy = st;
      write_checkpoint(copy);
      // Re-synchronise the live run exactly as a restart from this checkpoint would.
      engine->restore(copy, engine->restart_extra());
    }
    if (!opt.quiet && seconds_since(t_progress) >= scene.output.progress_interval_s) {
      t_progress = Clock::now();
      const double wall = seconds_since(t_loop);
      const double ev_rate = static_cast<double>(cs.events - c0.events) / wall;
      const double co_rate = static_cast<double>(cs.collisions - c0.collisions) / wall;
      const double frac = std::isfinite(t_end) ? time_now / t_end : 0.0;
      const double eta = frac > 0.0 ? wall * (1.0 - frac) / frac : NAN;
      std::fprintf(stderr,
                   "[granular] t* %.3f/%.3f (%4.1f%%) %s | events/s %.3g | collisions/s %.3g | "
                   "T* %.4g | ETA %s\n",
                   time_now, t_end, 100.0 * frac, production ? "prod" : "equil", ev_rate,
                   co_rate, basic.last("T"), hms(eta).c_str());
    }
  }
  const double loop_wall = seconds_since(t_loop);
  const core::ParticleState final_state = engine->state();
  const core::EngineCounters cf = engine->counters();
  write_checkpoint(final_state);
  const core::Sample final_sample{final_state, cf.events, cf.collisions, true};
  for (core::Observer* o : opt.observers) o->on_finish(final_sample);
  if (writer) {
    writer->on_finish(final_sample);
    writer.reset();
  }

  // ---- summary ---------------------------------------------------------------------------
  nlohmann::json j;
  const int blocks = scene.output.block_count;
  const auto& ser = basic.series();
  auto series = [&](const char* k) {
    auto it = ser.find(k);
    return it == ser.end() ? std::vector<double>{} : it->second;
  };
  auto put = [&](const std::string& key, const char* name) {
    const auto m = steady_average(series(name), blocks);
    j[key] = m.mean;
    j[key + "_err"] = m.error;
  };
  j["code_version"] = opt.code_version;
  j["engine"] = engine->name();
  j["n_particles"] = scene.particles.count;
  j["solid_fraction"] = scene.particles.solid_fraction;
  j["events"] = cf.events - c0.events;
  j["collisions"] = cf.collisions - c0.collisions;
  j["cell_crossings"] = cf.cell_crossings - c0.cell_crossings;
  j["invalid_events"] = cf.invalid_events - c0.invalid_events;
  j["regularised_collisions"] = cf.regularised - c0.regularised;
  j["rapid_collisions"] = cf.rapid - c0.rapid;
  if (cf.rapid - c0.rapid > 0 && !opt.quiet)
    std::fprintf(stderr,
                 "[granular] warning: %lld collisions followed the particle's previous one within "
                 "1e-10 max(1, t) time units: inelastic collapse; regularise with collision.tc "
                 "(TC model)\n",
                 static_cast<long long>(cf.rapid - c0.rapid));
  j["steps"] = cf.steps - c0.steps;
  j["force_evaluations"] = cf.force_evaluations - c0.force_evaluations;
  j["wall_time_s"] = loop_wall;
  j["init_wall_time_s"] = init_wall;
  j["events_per_second"] = static_cast<double>(cf.events - c0.events) / loop_wall;
  j["collisions_per_second"] = static_cast<double>(cf.collisions - c0.collisions) / loop_wall;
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
  nlohmann::json p = nlohmann::json::array(), pe = nlohmann::json::array();
  static const char* kAxes = "xyz";
  for (int a = 0; a < 3; ++a) {
    nlohmann::json row = nlohmann::json::array(), rowe = nlohmann::json::array();
    for (int b = 0; b < 3; ++b) {
      const std::string name = std::string("P_") + kAxes[a] + kAxes[b];
      const auto m = steady_average(series(name.c_str()), blocks);
      row.push_back(m.mean);
      rowe.push_back(m.error);
    }
    p.push_back(row);
    pe.push_back(rowe);
  }
  j["P_star"] = p;
  j["P_star_err"] = pe;
  j["units"] = {{"length_m", units.length}, {"mass_kg", units.mass}, {"time_s", units.time},
                {"note", "T* = theta/(sigma gamma_dot)^2, t* = t gamma_dot, "
                         "P* = P/(rho_p sigma^2 gamma_dot^2); axes x flow, y vorticity, z gradient"}};
  j["scene"] = scene.source_text;
  RunResult result;
  result.summary_json = j.dump(2);
  result.interrupted = interrupted;
  if (!opt.out_dir.empty()) {
    std::ofstream f(opt.out_dir + "/summary.json");
    f << result.summary_json << "\n";
  }
  return result;
}

}  // namespace granular::compare
