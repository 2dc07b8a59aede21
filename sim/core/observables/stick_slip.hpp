#pragma once
/// @file stick_slip.hpp
/// Stick and slip phases of a spring-driven wall (paper Sec. IV B) from its spring force F(t),
/// sampled at times t. The motor pulls the spring at speed V0. While the wall sticks, F grows
/// at the rate K V0. In a slip the wall overtakes the motor and F drops.
///
/// The signal's increments are classified per sample interval:
///  - stick: F grows at least at `stick_fraction` (default 1/2) of K V0;
///  - slip: a maximal run of intervals in which F falls, whose whole drop exceeds
///    `drop_threshold` (default 3) times K V0 times the mean sample interval, so that noise
///    around a steady slide is not counted.
/// A slip's force drop is the fall of F from the run's first to its last sample, and its
/// duration is the run's span. The stick phases are the maximal runs of stick intervals.
#include <cstddef>
#include <vector>

namespace granular::core::observables {

struct StickSlipOptions {
  double stick_fraction = 0.5;  ///< stick: dF/dt >= this * K V0
  double drop_threshold = 3.0;  ///< slip: a fall of more than this * K V0 * mean interval
};

struct StickSlipPhases {
  std::size_t slips = 0;        ///< slip events
  double slip_rate = 0.0;       ///< slips per unit time (over the whole signal)
  double stick_fraction = 0.0;  ///< share of the time in stick phases
  double mean_stick_duration = 0.0, mean_slip_duration = 0.0;
  double mean_drop = 0.0, max_drop = 0.0;  ///< force drops, in the units of F
  std::vector<double> slip_start, slip_end, drop;  ///< each slip: times and force drop
};

/// Throws std::invalid_argument for sizes that differ, fewer than 3 samples, times that do not
/// increase, or a non-positive rate `k_v0` (K V0, in F's units per unit time).
[[nodiscard]] StickSlipPhases stick_slip_phases(const std::vector<double>& t,
                                                const std::vector<double>& f, double k_v0,
                                                const StickSlipOptions& options = {});

}  // namespace granular::core::observables
