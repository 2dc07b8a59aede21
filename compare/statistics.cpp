#include "compare/statistics.hpp"

#include <cmath>
#include <cstddef>

namespace granular::compare {

MeanError block_average(const std::vector<double>& series, int blocks) {
  MeanError r;
  const std::size_t n = series.size();
  if (n == 0) return r;
  std::size_t b = static_cast<std::size_t>(blocks < 1 ? 1 : blocks);
  if (n < b) b = n;
  const std::size_t len = n / b;
  const std::size_t start = n - len * b;
  std::vector<double> means(b, 0.0);
  for (std::size_t k = 0; k < b; ++k) {
    double s = 0.0;
    for (std::size_t i = 0; i < len; ++i) s += series[start + k * len + i];
    means[k] = s / static_cast<double>(len);
  }
  double m = 0.0;
  for (double x : means) m += x;
  m /= static_cast<double>(b);
  double var = 0.0;
  for (double x : means) var += (x - m) * (x - m);
  r.mean = m;
  r.blocks = static_cast<int>(b);
  r.error = b > 1 ? std::sqrt(var / static_cast<double>(b - 1) / static_cast<double>(b)) : 0.0;
  return r;
}

}  // namespace granular::compare
