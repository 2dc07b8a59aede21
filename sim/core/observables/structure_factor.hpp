#pragma once
/// @file structure_factor.hpp
/// Static structure factor along the gradient axis and the collective intermediate scattering
/// function (seed Eq. 27, THEORY.md 3.2):
/// \f[ Q(k,t) = N^{-1/2} \sum_j e^{i k z_j(t)}, \quad F(k,t) = \langle Q(k,0) Q(-k,t) \rangle,
///     \quad S(k) = F(k,0) \f]
/// with k = k_z = 2 pi m / L_z, m = 1..M.
#include <complex>
#include <cstddef>
#include <deque>
#include <span>
#include <vector>

#include "sim/core/observables/block_averager.hpp"
#include "sim/core/observer.hpp"
#include "sim/core/state.hpp"
#include "sim/core/vec.hpp"

namespace granular::core::observables {

/// Q(k_m) = N^{-1/2} sum_j exp(i k_m z_j), k_m = 2 pi m / lz, m = 1..m_max (index m - 1).
/// The phases are built by repeated multiplication, e^{i m k_1 z} = (e^{i k_1 z})^m, whose
/// rounding error grows ~ m * 1e-16. Empty input gives zeros.
[[nodiscard]] std::vector<std::complex<double>> density_modes_z(std::span<const Vec3> x, double lz,
                                                                std::size_t m_max);

/// S(k_m) = |Q(k_m)|^2 = (1/N) |sum_j exp(i k_m z_j)|^2 for one configuration, m = 1..m_max.
/// Ideal gas: 1 on average; perfect layers of spacing d = lz / n: N at m = n (Bragg).
[[nodiscard]] std::vector<double> structure_factor_z(std::span<const Vec3> x, double lz,
                                                     std::size_t m_max);

struct StructureFactorOptions {
  std::size_t m_max = 64;   ///< modes k_m = 2 pi m / L_z, m = 1..m_max
  std::size_t max_lag = 0;  ///< F(k, t) up to this many samples (0: S(k) only)
  std::size_t block_count = BlockAverager::kDefaultBlocks;
  bool production_only = true;
  double interval_tolerance = 1e-6;  ///< relative, on equal sample spacing (when max_lag > 0)
};

struct StructureFactorResult {
  double lz = 0.0;
  std::vector<double> k;    ///< k_m
  std::vector<Estimate> s;  ///< S(k_m), block-averaged over samples
  std::size_t samples = 0;
  double sample_interval = 0.0;  ///< when max_lag > 0
  std::vector<double> lag_time;  ///< l h, l = 0..max_lag
  /// F(k_m, l h) = <Re Q(k_m, t0) conj(Q(k_m, t0 + l h))> over all origins t0, [m - 1][l];
  /// F(k, 0) = S(k). The imaginary part vanishes by time-reversal symmetry and is dropped.
  std::vector<std::vector<Estimate>> f;
};

/// Accumulates S(k_z) at every sample and, optionally, F(k_z, t) using every sample as a time
/// origin (a ring of the last max_lag Q vectors: memory m_max * max_lag complex numbers).
/// L_z is taken from the first state's box (a change later throws std::runtime_error).
class StructureFactorObserver : public Observer {
 public:
  explicit StructureFactorObserver(StructureFactorOptions options);
  void on_sample(const Sample& s) override;
  void add(const ParticleState& state);
  [[nodiscard]] StructureFactorResult result() const;

 private:
  StructureFactorOptions options_;
  BlockAverager s_;
  BlockAverager f_;  ///< one sample per completed origin: [m][lag]
  std::deque<std::vector<std::complex<double>>> history_;  ///< newest at the back
  std::deque<std::vector<double>> pending_;                ///< per origin, [m][lag] partial sums
  double lz_ = 0.0;
  double t_prev_ = 0.0;
  double interval_ = 0.0;
  std::size_t samples_ = 0;
};

}  // namespace granular::core::observables
