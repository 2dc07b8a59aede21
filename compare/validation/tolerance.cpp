#include "compare/validation/tolerance.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace granular::compare::validation {
namespace {

double finite_or_zero(double x) { return std::isfinite(x) ? x : 0.0; }

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

}  // namespace

ToleranceKind parse_tolerance_kind(const std::string& name) {
  if (name == "rel") return ToleranceKind::kRel;
  if (name == "abs") return ToleranceKind::kAbs;
  if (name == "sigma") return ToleranceKind::kSigma;
  if (name == "above") return ToleranceKind::kAbove;
  if (name == "below") return ToleranceKind::kBelow;
  if (name == "range") return ToleranceKind::kRange;
  throw std::invalid_argument("tolerance kind \"" + name +
                              "\": allowed values: rel abs sigma above below range");
}

std::string tolerance_kind_name(ToleranceKind kind) {
  switch (kind) {
    case ToleranceKind::kRel: return "rel";
    case ToleranceKind::kAbs: return "abs";
    case ToleranceKind::kSigma: return "sigma";
    case ToleranceKind::kAbove: return "above";
    case ToleranceKind::kBelow: return "below";
    case ToleranceKind::kRange: return "range";
  }
  return "?";
}

void check_tolerance(const Tolerance& t) {
  if (!std::isfinite(t.value) || t.value < 0.0)
    throw std::invalid_argument("tolerance value must be finite and >= 0");
  if (!std::isfinite(t.sigma) || t.sigma < 0.0)
    throw std::invalid_argument("tolerance sigma must be finite and >= 0");
  if (t.kind == ToleranceKind::kSigma && t.value <= 0.0)
    throw std::invalid_argument("tolerance kind \"sigma\" needs value > 0 (standard errors)");
  if (t.kind == ToleranceKind::kSigma && t.sigma != 0.0)
    throw std::invalid_argument("tolerance kind \"sigma\" takes its allowance in value, not sigma");
  if ((t.kind == ToleranceKind::kRel || t.kind == ToleranceKind::kAbs) && t.value == 0.0 &&
      t.sigma == 0.0)
    throw std::invalid_argument("tolerance rel/abs with value = 0 and sigma = 0 demands equality");
  if (t.reason.empty()) throw std::invalid_argument("tolerance reason is required");
}

std::string describe(const Tolerance& t) {
  std::string s = tolerance_kind_name(t.kind);
  switch (t.kind) {
    case ToleranceKind::kRel:
    case ToleranceKind::kAbs:
    case ToleranceKind::kSigma: s.append(" ").append(number(t.value)); break;
    case ToleranceKind::kAbove:
    case ToleranceKind::kBelow:
      if (t.value > 0.0) s.append(" by ").append(number(t.value));
      break;
    case ToleranceKind::kRange: break;
  }
  if (t.sigma > 0.0) s.append(" +").append(number(t.sigma)).append("s");
  return s;
}

Verdict apply_tolerance(const Tolerance& t, const Measured& m, const ReferenceValue& r) {
  check_tolerance(t);
  Verdict v;
  v.text = describe(t);
  const double s = std::hypot(finite_or_zero(m.error), finite_or_zero(r.error));
  v.combined_error = s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (t.kind == ToleranceKind::kRange) {
    if (!r.low || !r.high) throw std::invalid_argument("tolerance kind \"range\" needs a reference range");
    const double lo = *r.low - t.sigma * s, hi = *r.high + t.sigma * s;
    v.relative = nan;
    v.deviation = m.value < *r.low ? m.value - *r.low : (m.value > *r.high ? m.value - *r.high : 0.0);
    v.allowed = t.sigma * s;
    v.pass = std::isfinite(m.value) && m.value >= lo && m.value <= hi;
    return v;
  }
  if (r.low || r.high)
    throw std::invalid_argument("a reference range needs tolerance kind \"range\"");
  const double d = m.value - r.value;
  v.deviation = d;
  v.relative = r.value != 0.0 ? d / std::abs(r.value) : nan;
  const double ar = std::abs(r.value);
  switch (t.kind) {
    case ToleranceKind::kRel:
      v.allowed = t.value * ar + t.sigma * s;
      v.pass = std::abs(d) <= v.allowed;
      break;
    case ToleranceKind::kAbs:
      v.allowed = t.value + t.sigma * s;
      v.pass = std::abs(d) <= v.allowed;
      break;
    case ToleranceKind::kSigma:
      v.allowed = t.value * s;
      v.pass = s > 0.0 && std::abs(d) <= v.allowed;
      break;
    case ToleranceKind::kAbove:
      v.allowed = t.value * ar - t.sigma * s;
      v.pass = d > v.allowed;
      break;
    case ToleranceKind::kBelow:
      v.allowed = t.value * ar - t.sigma * s;
      v.pass = -d > v.allowed;
      break;
    case ToleranceKind::kRange: break;
  }
  if (!std::isfinite(m.value) || !std::isfinite(r.value)) v.pass = false;
  return v;
}

}  // namespace granular::compare::validation
