#include "sim/core/observables/signal_pdf.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/core/constants.hpp"

namespace granular::core::observables {
namespace {

/// max |F_n - F| over the sorted sample (both sides of each step).
template <class Cdf>
double ks_distance(const std::vector<double>& sorted, Cdf cdf) {
  const double n = static_cast<double>(sorted.size());
  double d = 0.0;
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    const double f = cdf(sorted[k]);
    d = std::max({d, std::abs(static_cast<double>(k + 1) / n - f), std::abs(f - static_cast<double>(k) / n)});
  }
  return d;
}

}  // namespace

SignalPdf signal_pdf(const std::vector<double>& x, std::size_t bins) {
  if (x.size() < 2) throw std::invalid_argument("signal PDF: needs at least 2 samples");
  if (bins < 1) throw std::invalid_argument("signal PDF: needs at least 1 bin");
  for (std::size_t k = 0; k < x.size(); ++k)
    if (!std::isfinite(x[k]))
      throw std::invalid_argument("signal PDF: sample " + std::to_string(k) + " is not finite");
  std::vector<double> s(x);
  std::sort(s.begin(), s.end());
  const double lo = s.front(), hi = s.back();
  if (!(hi > lo)) throw std::invalid_argument("signal PDF: the signal is constant");
  const double n = static_cast<double>(s.size());
  double mean = 0.0;
  for (double v : s) mean += v;
  mean /= n;
  double var = 0.0;
  for (double v : s) var += (v - mean) * (v - mean);
  var /= n;  // the ML estimate

  SignalPdf out;
  out.samples = s.size();
  const double width = (hi - lo) / static_cast<double>(bins);
  out.edges.resize(bins + 1);
  for (std::size_t b = 0; b <= bins; ++b) out.edges[b] = lo + width * static_cast<double>(b);
  out.density.assign(bins, 0.0);
  for (double v : s)
    out.density[std::min(bins - 1, static_cast<std::size_t>((v - lo) / width))] += 1.0 / (n * width);

  const double sd = std::sqrt(var);
  out.gaussian.law = "gaussian";
  out.gaussian.names = {"mu", "sigma"};
  out.gaussian.values = {mean, sd};
  out.gaussian.log_likelihood = -0.5 * std::log(2.0 * kPi * var) - 0.5;
  out.gaussian.ks_distance =
      ks_distance(s, [&](double v) { return 0.5 * std::erfc(-(v - mean) / (sd * std::sqrt(2.0))); });

  const double m = mean - lo;
  out.exponential.law = "exponential";
  out.exponential.names = {"x0", "mean_excess"};
  out.exponential.values = {lo, m};
  out.exponential.log_likelihood = -std::log(m) - 1.0;
  out.exponential.ks_distance = ks_distance(s, [&](double v) { return 1.0 - std::exp(-(v - lo) / m); });
  return out;
}

}  // namespace granular::core::observables
