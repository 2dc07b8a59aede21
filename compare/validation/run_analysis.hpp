#pragma once
/// @file run_analysis.hpp
/// The analysis observers attached to every validation run (layer profiles, velocity and spin
/// PDFs, Q6 bond order, mean-square displacement, mixing, free times) and the conversion of their
/// results, together with the run driver's summary, into the run record (JSON): one entry per
/// observable of observable_names() with value and standard error, plus the arrays the report's
/// figures need.
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "sim/core/observer.hpp"
#include "sim/core/scene.hpp"

namespace granular::compare::validation {

/// Version of the analysis settings below; part of the run cache key (bump when they change).
inline constexpr int kAnalysisVersion = 6;  // 6: bed and flowing layers (Fig. 20)

/// Settings shared by all runs (reduced units).
struct AnalysisSettings {
  std::size_t layers = 12;             ///< profile / PDF layers along z
  std::size_t mixing_layers = 20;      ///< mixing-profile layers along z
  double bond_cutoff = 1.2;            ///< Q6 neighbour cutoff (SPEC §3)
  double velocity_range = 12.0;        ///< PDF range [-r, r] of peculiar velocities
  std::size_t velocity_bins = 241;
  double spin_range = 8.0;
  std::size_t spin_bins = 161;
  std::size_t msd_max_lag_cap = 400;   ///< MSD lags, at most this many samples
  double msd_lag_fraction = 0.25;      ///< longest lag = this fraction of production
  double pdf_fit_lo = 0.5;             ///< ln(-ln p) slope fit window, in standard deviations
  double pdf_fit_hi = 3.0;
};

class RunAnalysis {
 public:
  RunAnalysis(const core::Scene& scene, AnalysisSettings settings = {});
  ~RunAnalysis();
  RunAnalysis(const RunAnalysis&) = delete;
  RunAnalysis& operator=(const RunAnalysis&) = delete;

  /// Observers to pass in RunOptions::observers (owned by this object).
  [[nodiscard]] std::vector<core::Observer*> observers();

  /// Run record: {"measurements": {name: {value, error, note}}, "arrays": {...}, "scene_info"}.
  /// `summary_json` is compare::RunResult::summary_json.
  [[nodiscard]] nlohmann::json record(const std::string& summary_json) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Free-time exponent from a run record's stored histogram, fitted (binned maximum likelihood,
/// Virkar & Clauset 2014) on [lo, hi] x the mean free time. Returns {alpha, error}; NaN alpha
/// when the window holds fewer than 2 bins with counts.
struct AlphaFit {
  double alpha = 0.0;
  double error = 0.0;
  double tau_lo = 0.0, tau_hi = 0.0;  ///< edges used (reduced time)
  std::uint64_t samples = 0;
};
AlphaFit free_time_alpha(const nlohmann::json& run_record, double lo, double hi);

}  // namespace granular::compare::validation
