#pragma once
/// @file offline_analysis.hpp
/// Off-line analysis of an H5MD trajectory written by `granular run --out`
/// (sim/io/h5md_writer.hpp layout), frame by frame, with the same observables the on-line
/// validation uses (sim/core/observables/): profiles | pdf | q6 | msd | mixing | sk, and `export`
/// (the frames for viewers, sim/io/frame_export.hpp). A signal (FILE.csv with time [s] and value,
/// or FILE.h5:OBSERVABLE[k] of a run's observables.h5) takes pdf | cwt. Free times need every
/// collision and are on-line only (`granular validate`, or an observer attached to a run).
/// Both front ends call analyze(): `granular analyze` prints its text or JSON, the Python
/// module's granular.analyze returns the JSON as a dict.
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "sim/core/observables/bond_order.hpp"

namespace granular::compare {

struct AnalyzeArgs {
  std::string file;
  std::string observable;
  std::size_t layers = 12;
  double cutoff = core::observables::kDefaultBondCutoff;
  std::size_t max_lag = 0;
  std::size_t modes = 32;
  double t_from = -std::numeric_limits<double>::infinity();
  double t_to = std::numeric_limits<double>::infinity();
  double velocity_range = 12.0;
  std::size_t bins = 241;
  double tracer_slab = -1.0;  ///< msd: tag |Z*| < this at each origin (< 0: 0.1 between walls)
  // Signals (pdf | cwt of SOURCE = FILE.csv or FILE.h5:OBSERVABLE[k]):
  std::size_t signal_bins = 40;
  std::size_t periods = 64;
  double period_min = 0.0, period_max = 0.0;  ///< [s]; 0: automatic
  double omega0 = 6.0;
  std::size_t max_times = 1000;  ///< cwt: modulus map columns at most
  bool json_out = false;         ///< the CLI prints the JSON instead of the text
  // export:
  std::string format = "extxyz";
  std::string output;
  bool unwrapped = false;
  bool force = false;
};

/// One option of the analyses, described once for both front ends: `granular analyze --NAME`
/// and granular.analyze(..., PYTHON_NAME=...).
struct AnalyzeOption {
  enum class Kind { kCount, kNumber, kText, kFlag };
  std::string name;         ///< as on the command line, without the dashes ("max-lag", "from")
  std::string python_name;  ///< the keyword in Python ("max_lag", "t_from": `from` is reserved)
  std::string alias;        ///< a short command-line form ("-o"), or ""
  Kind kind = Kind::kNumber;
  std::string help;
  bool show_default = true;  ///< the CLI help shows the default value
  std::function<std::size_t&(AnalyzeArgs&)> count;
  std::function<double&(AnalyzeArgs&)> number;
  std::function<std::string&(AnalyzeArgs&)> text;
  std::function<bool&(AnalyzeArgs&)> flag;
};

/// Every option of AnalyzeArgs but the source, the observable and json_out.
[[nodiscard]] const std::vector<AnalyzeOption>& analyze_options();

/// The result of one analysis: the JSON document (`--json`) and the text table.
struct AnalysisOutput {
  std::string json;
  std::string text;
};

/// Runs the analysis. Throws std::runtime_error (naming the file, the observable or the option)
/// on bad input; io errors name the file.
[[nodiscard]] AnalysisOutput analyze(const AnalyzeArgs& a);

}  // namespace granular::compare
