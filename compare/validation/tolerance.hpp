#pragma once
/// @file tolerance.hpp
/// Acceptance rules of validation cases. Semantics are stated here once and tested
/// (tests/compare/validation_tolerance_test.cpp); tolerances are never percentages.
///
/// Notation: m +- e_m the measured value and its standard error, r +- e_r the reference and its
/// uncertainty (0 for theory values), s = sqrt(e_m^2 + e_r^2) the combined standard error,
/// k = Tolerance::sigma the statistical allowance (number of standard errors, default 0).
///
///  kind    passes when                                   use
///  rel     |m - r| <= value |r| + k s                    model error (+ statistics)
///  abs     |m - r| <= value + k s                        same, absolute
///  sigma   |m - r| <= value s                            purely statistical agreement
///  above   m - r > value |r| - k s                       sign of a deviation: m exceeds r
///  below   r - m > value |r| - k s                       sign of a deviation: m is below r
///  range   low - k s <= m <= high + k s                  a published range [low, high]
///
/// For `above`/`below`, value is the minimum relative excess (0: any excess) and k > 0 relaxes
/// the test by k standard errors (a measured value statistically compatible with r passes);
/// k < 0 is not allowed: use value for a margin. For `range`, r is ignored; low/high come from
/// the reference. A NaN measured value never passes; NaN errors count as 0 in s, and `sigma`
/// with s = 0 fails (no error estimate, nothing to compare with).
#include <optional>
#include <string>

namespace granular::compare::validation {

enum class ToleranceKind { kRel, kAbs, kSigma, kAbove, kBelow, kRange };

struct Tolerance {
  ToleranceKind kind = ToleranceKind::kRel;
  double value = 0.0;
  double sigma = 0.0;   ///< k, statistical allowance in standard errors (>= 0)
  std::string reason;   ///< why this tolerance (written in the case file; required)
};

/// Parses "rel" | "abs" | "sigma" | "above" | "below" | "range"; throws std::invalid_argument.
ToleranceKind parse_tolerance_kind(const std::string& name);
std::string tolerance_kind_name(ToleranceKind kind);

struct Measured {
  double value = 0.0;
  double error = 0.0;
};

/// The reference as the tolerance sees it: a value (with uncertainty) or a range.
struct ReferenceValue {
  double value = 0.0;
  double error = 0.0;
  std::optional<double> low, high;  ///< set for published ranges
};

struct Verdict {
  bool pass = false;
  double deviation = 0.0;      ///< m - r (for ranges: distance outside the range, 0 inside)
  double relative = 0.0;       ///< (m - r)/|r| (NaN when r = 0 or a range)
  double allowed = 0.0;        ///< the bound |m - r| was compared with (signed forms: margin)
  double combined_error = 0.0; ///< s
  std::string text;            ///< e.g. "rel 5% + 2 sigma", for tables
};

/// Applies the rule. Throws std::invalid_argument when a range is needed but missing, or when
/// value/sigma are negative.
Verdict apply_tolerance(const Tolerance& tolerance, const Measured& measured,
                        const ReferenceValue& reference);

/// Checks a tolerance for consistency (kind vs. fields); throws std::invalid_argument.
void check_tolerance(const Tolerance& tolerance);

/// Compact description used in tables: "rel 0.05 +2s", "above", "range", "sigma 3".
std::string describe(const Tolerance& tolerance);

}  // namespace granular::compare::validation
