#pragma once
/// @file run_driver.hpp
/// `granular run`: builds the engine a scene asks for, schedules sampling, H5MD frames,
/// checkpoints and progress, and writes summary.json. The only place that owns the run loop.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/core/engine.hpp"
#include "sim/core/scene.hpp"

namespace granular::compare {

struct RunOptions {
  std::string out_dir;        ///< empty: no files, summary to stdout only
  std::string resume_from;    ///< checkpoint to continue from (scene taken from it)
  bool quiet = false;         ///< no progress lines
  std::string code_version = "unknown";
  /// Extra observers (analysis): they receive every collision, every sample through on_sample
  /// (equilibration samples too: check Sample::production), and on_finish at the end. Not owned.
  std::vector<core::Observer*> observers;
};

/// Engine factory over the engines this build provides (the one switch on Scene::engine).
std::unique_ptr<core::Engine> make_engine(const core::Scene& scene);
std::unique_ptr<core::Engine> make_engine(const core::Scene& scene, const core::ParticleState& s);

/// Result of a run: the summary (also written as out_dir/summary.json).
struct RunResult {
  std::string summary_json;
  bool interrupted = false;
};

/// Runs the scene to its end (or SIGINT, which writes a final checkpoint and closes files).
RunResult run_scene(const core::Scene& scene, const RunOptions& options);

/// Installs the SIGINT/SIGTERM handler that makes run_scene stop cleanly at the next sample.
void install_interrupt_handler();

}  // namespace granular::compare
