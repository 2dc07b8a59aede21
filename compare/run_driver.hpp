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
#include "sim/io/scene_file.hpp"

namespace granular::compare {

struct RunOptions {
  std::string out_dir;      ///< empty: no files, summary to stdout only
  std::string resume_from;  ///< checkpoint to continue from (scene taken from it)
  bool quiet = false;       ///< no progress lines (warnings are still printed)
  bool force = false;       ///< allow writing into a non-empty out_dir (replacing its files)
  std::string code_version = "unknown";
  /// Extra observers (analysis): they receive every collision, every sample through on_sample
  /// (equilibration samples too: check Sample::production), and on_finish at the end. Not owned.
  std::vector<core::Observer*> observers;
  /// Where progress lines and warnings go (each a whole line with its newline); empty: stderr.
  /// The Python module sends them to sys.stderr, which notebooks show.
  std::function<void(const std::string&)> message_sink;
};

/// Engine factory over the engines this build provides (the one switch on Scene::engine).
std::unique_ptr<core::Engine> make_engine(const core::Scene& scene);
std::unique_ptr<core::Engine> make_engine(const core::Scene& scene, const core::ParticleState& s);

/// Result of a run: the summary (also written as out_dir/summary.json).
struct RunResult {
  std::string summary_json;
  bool interrupted = false;
};

/// Runs the scene to its end, or until a stop request (SIGINT/SIGTERM through
/// install_interrupt_handler(), or core::request_interrupt()), which ends the run within a
/// fraction of a second, writes a final checkpoint from which --resume continues bit for bit,
/// and closes the files. Refuses, before anything is written: a non-empty out_dir (unless
/// force), a scene whose estimated memory exceeds what the machine has, a checkpoint whose
/// state is invalid or does not belong to the scene, and a run that would end before the
/// checkpoint's time.
RunResult run_scene(const core::Scene& scene, const RunOptions& options);

/// Scene keys that may change when a run is resumed: run lengths and stopping rules, and the
/// output cadence. Throws core::SceneError naming the first other key in `overrides`.
void check_resume_overrides(const std::vector<io::Override>& overrides);

/// Installs the SIGINT/SIGTERM handler that makes run_scene stop cleanly (core/interrupt.hpp).
void install_interrupt_handler();

/// Bytes a run of `scene` will need at its peak (engine data, state copies, initial state and
/// output buffers), an estimate for refusing scenes that cannot fit.
[[nodiscard]] std::size_t estimate_run_memory(const core::Scene& scene);

/// Relative cost of a run, for starting the longest first when runs share threads or ranks:
/// particles x reduced length x the Enskog collision-rate factor phi g0_CS(phi) (the temperature
/// is not known beforehand). Comparable between runs of one engine only.
[[nodiscard]] double estimate_run_cost(const core::Scene& scene);

/// Bytes of memory this process can still get: MemAvailable, bounded by a cgroup limit and by
/// the address-space limit (ulimit -v).
[[nodiscard]] std::size_t available_memory();

}  // namespace granular::compare
