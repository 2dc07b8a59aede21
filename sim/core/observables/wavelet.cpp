#include "sim/core/observables/wavelet.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_complex.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/core/constants.hpp"

namespace granular::core::observables {

double morlet_period(double scale, double omega0) {
  return 4.0 * kPi * scale / (omega0 + std::sqrt(2.0 + omega0 * omega0));
}

double morlet_scale(double period, double omega0) {
  return period * (omega0 + std::sqrt(2.0 + omega0 * omega0)) / (4.0 * kPi);
}

CwtResult morlet_cwt(const std::vector<double>& signal, double dt, double t0,
                     const CwtOptions& options) {
  const std::size_t n = signal.size();
  if (n < 8) throw std::invalid_argument("wavelet transform: needs at least 8 samples, got " + std::to_string(n));
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("wavelet transform: sample interval must be > 0");
  if (!(options.omega0 >= 5.0)) throw std::invalid_argument("wavelet transform: omega0 must be >= 5");
  if (options.periods < 2) throw std::invalid_argument("wavelet transform: needs at least 2 periods");
  const double duration = dt * static_cast<double>(n);
  const double p_lo = options.period_min > 0.0 ? options.period_min : 4.0 * dt;
  const double p_hi = options.period_max > 0.0 ? options.period_max : duration / 3.0;
  if (!(p_lo >= 2.0 * dt && p_hi > p_lo && p_hi <= duration))
    throw std::invalid_argument("wavelet transform: periods must satisfy 2 dt <= min < max <= duration");
  double mean = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(signal[k]))
      throw std::invalid_argument("wavelet transform: sample " + std::to_string(k) + " is not finite");
    mean += signal[k];
  }
  mean /= static_cast<double>(n);

  std::size_t m = 1;
  while (m < 2 * n) m <<= 1;
  // Interleaved complex arrays (re, im), as GSL expects.
  std::vector<double> spectrum(2 * m, 0.0);
  for (std::size_t k = 0; k < n; ++k) spectrum[2 * k] = signal[k] - mean;
  if (gsl_fft_complex_radix2_forward(spectrum.data(), 1, m) != GSL_SUCCESS)
    throw std::runtime_error("wavelet transform: GSL FFT failed");

  CwtResult r;
  r.time.resize(n);
  for (std::size_t k = 0; k < n; ++k) r.time[k] = t0 + dt * static_cast<double>(k);
  const std::size_t np = options.periods;
  r.period.resize(np);
  r.scale.resize(np);
  for (std::size_t j = 0; j < np; ++j) {
    r.period[j] = p_lo * std::pow(p_hi / p_lo, static_cast<double>(j) / static_cast<double>(np - 1));
    r.scale[j] = morlet_scale(r.period[j], options.omega0);
  }
  r.modulus.assign(np * n, 0.0);
  std::vector<double> work(2 * m);
  const double dw = 2.0 * kPi / (static_cast<double>(m) * dt);
  for (std::size_t j = 0; j < np; ++j) {
    const double a = r.scale[j];
    const double norm = std::sqrt(a) * std::sqrt(2.0 * kPi);
    for (std::size_t k = 0; k < m; ++k) {
      // Angular frequency of bin k (negative above the Nyquist bin); Psi vanishes there.
      const double w = k <= m / 2 ? dw * static_cast<double>(k) : -dw * static_cast<double>(m - k);
      const double x = a * w - options.omega0;
      const double psi = w > 0.0 ? norm * std::exp(-0.5 * x * x) : 0.0;
      work[2 * k] = spectrum[2 * k] * psi;
      work[2 * k + 1] = spectrum[2 * k + 1] * psi;
    }
    // GSL's inverse divides by m: that is the 1/(2 pi) dw sum with F = dt X.
    if (gsl_fft_complex_radix2_inverse(work.data(), 1, m) != GSL_SUCCESS)
      throw std::runtime_error("wavelet transform: GSL FFT failed");
    double* row = r.modulus.data() + j * n;
    for (std::size_t k = 0; k < n; ++k) row[k] = std::hypot(work[2 * k], work[2 * k + 1]);
  }
  r.coi.resize(n);
  r.ridge_period.resize(n);
  const double efold = morlet_period(1.0, options.omega0) / std::sqrt(2.0);  // period per sqrt(2) a
  for (std::size_t k = 0; k < n; ++k) {
    const double edge = dt * static_cast<double>(std::min(k + 1, n - k));
    r.coi[k] = edge * efold;
    std::size_t best = 0;
    for (std::size_t j = 1; j < np; ++j)
      if (r.at(j, k) > r.at(best, k)) best = j;
    r.ridge_period[k] = r.period[best];
  }
  return r;
}

}  // namespace granular::core::observables
