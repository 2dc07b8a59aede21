#pragma once
/// @file free_times.hpp
/// Free times between successive collisions of a particle (SPEC section 3, paper Sec. III):
/// distribution P(tau) on logarithmic bins, power-law tail fits and the mean free time.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/core/observables/block_averager.hpp"
#include "sim/core/observables/velocity_pdf.hpp"
#include "sim/core/observer.hpp"

namespace granular::core::observables {

/// Histogram with logarithmically spaced edges lo * 10^(k / bins_per_decade), k = 0..K, where
/// K = ceil(bins_per_decade * log10(hi / lo)) (the top edge is rounded up to a whole bin).
class LogHistogram {
 public:
  /// Throws std::invalid_argument unless 0 < lo < hi and bins_per_decade >= 1.
  LogHistogram(double lo, double hi, std::size_t bins_per_decade);
  void add(double value);
  /// PDF with geometric bin centres sqrt(b_k b_{k+1}); see Pdf for the normalisation.
  [[nodiscard]] Pdf pdf() const;
  [[nodiscard]] const std::vector<double>& edges() const { return edges_; }
  [[nodiscard]] const std::vector<std::uint64_t>& counts() const { return counts_; }
  [[nodiscard]] std::uint64_t total() const { return total_; }
  [[nodiscard]] std::uint64_t underflow() const { return under_; }
  [[nodiscard]] std::uint64_t overflow() const { return over_; }
  [[nodiscard]] std::size_t bins_per_decade() const { return per_decade_; }

 private:
  double lo_;
  std::size_t per_decade_;
  std::vector<double> edges_;
  std::vector<std::uint64_t> counts_;
  std::uint64_t total_ = 0;
  std::uint64_t under_ = 0;
  std::uint64_t over_ = 0;
};

/// Power-law tail P(tau) ~ tau^(-alpha) fitted on the bins lying entirely inside
/// [tau_lo, tau_hi].
struct PowerLawFit {
  double exponent = 0.0;        ///< alpha
  double exponent_error = 0.0;  ///< standard error (Poisson counts; see the fit functions)
  double tau_lo = 0.0;          ///< edges actually used
  double tau_hi = 0.0;
  std::size_t bins = 0;
  std::uint64_t samples = 0;  ///< counts in the used bins
};

/// Weighted least squares of ln p_k against ln tau_k (geometric centres), sigma = 1/sqrt(n_k),
/// empty bins skipped. For an exact power law the log-bin average keeps the slope, since the
/// bin-averaging factor is the same for every bin. Throws for fewer than 3 non-empty bins.
[[nodiscard]] PowerLawFit fit_power_law_least_squares(const LogHistogram& h, double tau_lo,
                                                      double tau_hi);

/// Maximum-likelihood exponent of a power law truncated to [B_lo, B_hi] (the used edges),
/// from the binned counts (Virkar & Clauset 2014, Ann. Appl. Stat. 8, 89, binned likelihood):
/// \f[ \ln L(\alpha) = \sum_k n_k \ln \frac{b_k^{1-\alpha} - b_{k+1}^{1-\alpha}}
///                               {B_{lo}^{1-\alpha} - B_{hi}^{1-\alpha}} \f]
/// maximised with Boost's Brent minimiser over alpha in [-10, 20]; the error is
/// 1/sqrt(-d^2 ln L / d alpha^2) (numerical second derivative). Valid for any alpha (the
/// alpha = 1 limit is handled). Throws for fewer than 2 used bins or no counts.
[[nodiscard]] PowerLawFit fit_power_law_max_likelihood(const LogHistogram& h, double tau_lo,
                                                       double tau_hi);

struct FreeTimeOptions {
  double tau_lo = 1e-6;  ///< histogram range (state time units)
  double tau_hi = 1e3;
  std::size_t bins_per_decade = 10;
  std::size_t block_count = BlockAverager::kDefaultBlocks;  ///< for the mean free time's error
  bool production_only = true;   ///< start recording at the first production sample
};

struct FreeTimeResult {
  LogHistogram histogram;
  /// Pooled mean of the recorded intervals; error = s.d. / sqrt(n), i.e. assuming independent
  /// intervals. (Block errors over intervals in completion order would be biased: the first
  /// block misses the long intervals still open at its end, the inspection paradox.)
  Estimate mean_interval;
  /// Rate estimate tau_f = N dt / n_c per sample interval (N particles in the sampled state,
  /// n_c collision participations: 2 per pair collision, 1 per wall collision), pooled as
  /// N T / n_c and block-averaged over sample intervals (time blocks). For a stationary
  /// renewal process this equals the mean free time. NaN before two samples.
  Estimate mean_free_time;
  std::uint64_t intervals = 0;
  std::uint64_t collisions = 0;  ///< collision records received while recording
};

/// Records, per particle, the time between successive collisions (pair or wall). The first
/// collision of each particle after recording starts opens its first interval. With
/// production_only, nothing is recorded until a sample with production = true arrives (so at
/// most one sample interval of production is lost); activate() starts recording explicitly.
/// The rate estimate needs on_sample calls (their states give N and the time).
class FreeTimeObserver : public Observer {
 public:
  explicit FreeTimeObserver(FreeTimeOptions options);
  void on_collision(const CollisionRecord& c) override;
  void on_sample(const Sample& s) override;
  void activate();
  [[nodiscard]] bool active() const { return active_; }
  [[nodiscard]] FreeTimeResult result() const;

 private:
  void record(std::int64_t particle, double t);

  FreeTimeOptions options_;
  LogHistogram histogram_;
  BlockAverager rate_;        ///< sums N dt and participations per sample interval
  std::vector<double> last_;  ///< last collision time per particle (NaN: none yet)
  double sum_tau_ = 0.0;
  double sum_tau2_ = 0.0;
  std::uint64_t intervals_ = 0;
  std::uint64_t collisions_ = 0;
  std::uint64_t participations_ = 0;  ///< since the last sample
  double t_sample_ = 0.0;
  bool have_sample_ = false;
  bool active_ = false;
};

}  // namespace granular::core::observables
