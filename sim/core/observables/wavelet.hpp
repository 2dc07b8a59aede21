#pragma once
/// @file wavelet.hpp
/// The complex Morlet continuous wavelet transform of a uniformly sampled signal (paper
/// Eqs. 28-29, Fig. 19), as the paper applies it to the wall stress:
///   C(a, b) = a^(-1/2) Int f(t) psi*((t - b) / a) dt,   psi(t) = exp(i w0 t) exp(-t^2 / 2).
/// All translations b of one scale a come from one FFT convolution (GSL's radix-2 FFT): with
/// F(w) the transform of f,
///   C(a, b) = a^(1/2) / (2 pi) Int F(w) Psi(a w) exp(i w b) dw,   Psi(w) = sqrt(2 pi) exp(-(w - w0)^2 / 2),
/// the Fourier transform of psi without its admissibility correction exp(-w0^2/2) (5e-9 at the
/// default w0 = 6). The signal's mean is removed and it is padded with zeros to a power of two at
/// least twice its length, so the convolution does not wrap around.
///
/// Scales are reported as Fourier periods, lambda = 4 pi a / (w0 + sqrt(2 + w0^2)) (the period
/// of the sine whose modulus peaks at scale a; Torrence & Compo 1998, Table 1). A sine
/// A cos(2 pi t / T) gives |C| = A sqrt(2 pi a) / 2 at its ridge. White noise of variance s^2
/// sampled at dt gives <|C|^2> = s^2 dt sqrt(pi) at every scale: a flat wavelet power, no ridge.
///
/// Cone of influence: at time t the transform is unaffected by the ends (the zero padding) for
/// scales whose e-folding time sqrt(2) a is shorter than the distance to the nearer end; `coi`
/// gives, per time, the largest such period.
#include <cstddef>
#include <vector>

namespace granular::core::observables {

struct CwtOptions {
  double omega0 = 6.0;            ///< Morlet centre frequency w0 (>= 5 for admissibility)
  double period_min = 0.0;        ///< smallest Fourier period [time units of dt]; 0: 4 dt
  double period_max = 0.0;        ///< largest; 0: a third of the signal's duration
  std::size_t periods = 64;       ///< number of periods, spaced geometrically
};

struct CwtResult {
  std::vector<double> time;       ///< sample times, t_n = t0 + n dt
  std::vector<double> period;     ///< Fourier periods lambda_j (ascending)
  std::vector<double> scale;      ///< wavelet scales a_j
  /// |C(a_j, t_n)| at index j * time.size() + n (period-major).
  std::vector<double> modulus;
  std::vector<double> coi;        ///< per time: largest period outside the cone of influence
  std::vector<double> ridge_period;  ///< per time: the period of maximum modulus
  [[nodiscard]] double at(std::size_t j, std::size_t n) const { return modulus[j * time.size() + n]; }
};

/// The transform of `signal` sampled at interval `dt` from time `t0`. Throws
/// std::invalid_argument for fewer than 8 samples, a non-positive or non-finite dt, a
/// non-finite sample, omega0 < 5, fewer than 2 periods, or a period range outside
/// [2 dt, signal duration].
[[nodiscard]] CwtResult morlet_cwt(const std::vector<double>& signal, double dt, double t0 = 0.0,
                                   const CwtOptions& options = {});

/// Fourier period of Morlet scale a, and its inverse.
[[nodiscard]] double morlet_period(double scale, double omega0);
[[nodiscard]] double morlet_scale(double period, double omega0);

}  // namespace granular::core::observables
