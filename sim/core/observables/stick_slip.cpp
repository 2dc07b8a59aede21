#include "sim/core/observables/stick_slip.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace granular::core::observables {

StickSlipPhases stick_slip_phases(const std::vector<double>& t, const std::vector<double>& f,
                                  double k_v0, const StickSlipOptions& o) {
  if (t.size() != f.size()) throw std::invalid_argument("stick-slip: t and F differ in size");
  if (t.size() < 3) throw std::invalid_argument("stick-slip: fewer than 3 samples");
  if (!(k_v0 > 0.0) || !std::isfinite(k_v0))
    throw std::invalid_argument("stick-slip: the loading rate K V0 must be > 0");
  for (std::size_t k = 1; k < t.size(); ++k)
    if (!(t[k] > t[k - 1])) throw std::invalid_argument("stick-slip: times must increase");
  enum Kind { kOther, kStick, kFall };
  const std::size_t m = t.size() - 1;
  const double min_drop = o.drop_threshold * k_v0 * (t.back() - t.front()) / static_cast<double>(m);
  std::vector<Kind> kind(m, kOther);
  for (std::size_t k = 0; k < m; ++k) {
    const double dt = t[k + 1] - t[k], df = f[k + 1] - f[k];
    if (df >= o.stick_fraction * k_v0 * dt) kind[k] = kStick;
    else if (df < 0.0) kind[k] = kFall;
  }
  StickSlipPhases out;
  double stick_time = 0.0, slip_time = 0.0;
  std::size_t sticks = 0;
  for (std::size_t k = 0; k < m;) {
    std::size_t e = k;
    while (e < m && kind[e] == kind[k]) ++e;  // the run [k, e)
    const double span = t[e] - t[k];
    if (kind[k] == kStick) {
      stick_time += span;
      ++sticks;
    } else if (kind[k] == kFall && f[k] - f[e] > min_drop) {
      slip_time += span;
      out.slip_start.push_back(t[k]);
      out.slip_end.push_back(t[e]);
      out.drop.push_back(f[k] - f[e]);
    }
    k = e;
  }
  const double total = t.back() - t.front();
  out.slips = out.drop.size();
  out.slip_rate = static_cast<double>(out.slips) / total;
  out.stick_fraction = stick_time / total;
  if (sticks > 0) out.mean_stick_duration = stick_time / static_cast<double>(sticks);
  if (out.slips > 0) {
    out.mean_slip_duration = slip_time / static_cast<double>(out.slips);
    double sum = 0.0;
    for (const double d : out.drop) {
      sum += d;
      out.max_drop = std::max(out.max_drop, d);
    }
    out.mean_drop = sum / static_cast<double>(out.slips);
  }
  return out;
}

}  // namespace granular::core::observables
