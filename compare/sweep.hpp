#pragma once
/// @file sweep.hpp
/// `granular sweep SCENE --vary key=v1,v2,... [--vary ...] --out DIR`: one run per point of the
/// Cartesian product of the varied keys (the last --vary changes fastest), spread over threads
/// and MPI ranks by distributed::run_farm, the longest expected run first.
///
/// DIR layout (rank 0 writes everything but the run directories):
///   plan.json               the scene, the --set overrides, the axes and every point's resolved
///                           scene; a DIR holding another plan is refused (no silent overwrite)
///   runs/<point>/           the run's own output (summary.json, trajectory.h5, observables.h5,
///                           checkpoint.h5), written by the rank that ran it; a run stopped by
///                           SIGINT/SIGTERM (a time limit) continues from its checkpoint on the
///                           next invocation (same scene and code), else it starts afresh
///   runs/<point>.json       its record: cache key, values, summary, where and how long it ran;
///                           a point whose record has the current key is not run again
///   runs/<point>.claim      left while the point runs: a rerun after a killed job reports it
///   sweep.json, sweep.csv   every point's values, status and scalar summary fields (the CSV has
///                           a commented header naming the scene and the code version)
#include <iosfwd>
#include <string>
#include <vector>

#include "sim/core/scene.hpp"
#include "sim/io/scene_file.hpp"

namespace granular::compare {

/// One varied key and its values (TOML value texts, as for --set).
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

/// Parses "key=v1,v2,..." (commas inside [...] or quotes do not split) or "key=start:stop:count"
/// (count evenly spaced numbers, both ends included). Throws std::invalid_argument.
SweepAxis parse_axis(const std::string& text);

struct SweepOptions {
  std::string scene_path;
  std::vector<io::Override> sets;   ///< applied to every point before its varied keys
  std::vector<SweepAxis> axes;
  std::string out_dir;
  int jobs = 1;                     ///< runs at once in each process
  bool force = false;               ///< rerun every point; accept a DIR holding another plan
  std::string code_version = "unknown";
  double rank_timeout_s = 120.0;
  double progress_interval_s = 30.0;
};

struct SweepPoint {
  std::string name;                 ///< NNN_key=value_...: its directory under DIR/runs
  std::vector<io::Override> values; ///< the varied keys of this point
  core::Scene scene;
  std::string key;                  ///< cache key: the resolved scene text and the code version
};

/// Every point, its scene loaded and checked: bad input throws before anything runs.
std::vector<SweepPoint> plan_sweep(const SweepOptions& options);

struct SweepResult {
  int points = 0;
  int cached = 0;
  int executed = 0;
  int failed = 0;                   ///< failed or lost (rerun next time)
  bool interrupted = false;
  bool worker = false;              ///< an MPI rank other than 0: rank 0 holds the results
  std::string table;                ///< the text table printed at the end
};

/// Runs the sweep (every rank of an MPI job calls it). Progress lines go to `log`.
SweepResult run_sweep(const SweepOptions& options, std::ostream& log);

}  // namespace granular::compare
