#pragma once
/// @file block_averager.hpp
/// Block averaging for correlated time series (Flyvbjerg & Petersen 1989, J. Chem. Phys. 91, 461):
/// the series is cut into contiguous blocks long compared with its correlation time, and the
/// standard error of the mean is estimated from the scatter of the block means. The block
/// length is not fixed: the blocking transformation halves the series level by level, and the
/// first level whose remaining lag-1 correlations are insignificant (the automatic test of
/// Jonsson 2018, Phys. Rev. E 98, 043304) gives the error, corrected for the correlation of
/// adjacent blocks that the test still leaves (see blocking()). A series too short for that
/// level to hold kPlateauBlocks blocks is flagged (Estimate::converged = false).
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace granular::core::observables {

/// A mean with its standard error. `error` is NaN when it cannot be estimated (fewer than two
/// blocks); `mean` is NaN when no sample carried weight. `effective_samples` is the number of
/// independent samples the error corresponds to (sample variance / error^2; NaN when unknown),
/// and `converged` is false when the blocking analysis found no plateau with at least
/// kPlateauBlocks blocks: the error is then a lower bound in all likelihood.
struct Estimate {
  double mean = 0.0;
  double error = 0.0;
  double effective_samples = std::numeric_limits<double>::quiet_NaN();
  bool converged = true;
};

/// Fewest blocks at the chosen blocking level for the error to count as converged. An error
/// from M blocks has a relative s.d. of about 1/sqrt(2 (M - 1)), 13 % at M = 32; below that
/// the test has too little power: for AR(1) series of 256 values with a correlation time of
/// 199 values (one independent sample), 78 % of the chosen levels still hold 16 blocks, 5 %
/// hold 32 (tests/core/blocking_test.cpp).
inline constexpr std::size_t kPlateauBlocks = 32;

/// One level of the blocking transformation.
struct BlockingLevel {
  std::size_t block_length = 1;  ///< input values per block (2^level)
  std::size_t blocks = 0;        ///< block means at this level
  double error = 0.0;            ///< s / sqrt(blocks - 1) of this level's block means
  double correlation = 0.0;      ///< lag-1 autocorrelation gamma_k / s_k^2 of the block means
  double statistic = 0.0;        ///< Jonsson's M_j: sum over levels >= j of n_k (gamma_k/s_k^2)^2
  double threshold = 0.0;        ///< chi-square 99 % quantile with (levels - j) degrees of freedom
};

/// The blocking analysis of a series of equally weighted values.
struct Blocking {
  double mean = 0.0;
  double error = std::numeric_limits<double>::quiet_NaN();  ///< at the chosen level
  double variance = 0.0;  ///< variance of the input values (1/(n-1))
  std::size_t level = 0;  ///< chosen level (index into levels)
  bool converged = false;  ///< the level holds >= kPlateauBlocks blocks, or the series is constant
  std::vector<BlockingLevel> levels;
};

/// Blocking analysis of `values` (time-ordered, stationary). Level k holds the means of
/// 2^k consecutive values (an odd value at the end of a level is dropped). For each level,
/// s_k^2 and the lag-1 autocovariance gamma_k of its n_k block means are computed; the chosen
/// level is the first j with M_j = sum_{k>=j} n_k (gamma_k/s_k^2)^2 below the 99 % quantile of
/// chi-square with as many degrees of freedom as levels from j on (Jonsson 2018). Its error is
///   s_j / sqrt(n_j - 1) * sqrt(1 + 2 rho_j),  rho_j = gamma_j / s_j^2 (floored at -1/4):
/// once the blocks are longer than the correlation time only adjacent blocks correlate, and
/// then the variance of the mean is exactly (s^2 / n)(1 + 2 rho_1). The plain s_j/sqrt(n_j - 1)
/// that the test alone gives is 18 % low in variance for AR(1) with rho = 0.9; the corrected
/// form is within 2 % (tests/core/blocking_test.cpp). For independent values it is the usual
/// standard error. Fewer than 2 values: error NaN.
[[nodiscard]] Blocking blocking(std::span<const double> values);

/// blocking() of a stored series as an Estimate (mean of all values, error, effective samples
/// = variance / error^2, converged).
[[nodiscard]] Estimate blocking_estimate(std::span<const double> series);

/// Streaming block averager for a vector of `dimension` weighted quantities.
///
/// Each call to add() is one sample. Samples are summed into blocks of `block_size()` samples.
/// The block size starts at 1 and doubles (adjacent blocks are merged pairwise) whenever the
/// number of complete blocks reaches 2 * min_block_count, so memory stays bounded and, once at
/// least min_block_count samples have arrived, between min_block_count and
/// 2 * min_block_count - 1 complete blocks of equal size are kept. The error is the blocking
/// analysis (see blocking()) of the complete blocks, so the blocks kept are the finest level
/// and the analysis finds the block length the correlations need; min_block_count = 128 gives
/// 7-8 levels.
///
/// Weighted (ratio) estimates: component k of a sample contributes value x_k with weight w_k
/// (e.g. a layer mean with the layer's particle count as weight; weight 0 = "not present").
/// The estimate is R = sum(w x) / sum(w) over all samples (complete blocks and the trailing
/// partial block). Its standard error uses the complete blocks b = 1..M as independent draws of
/// the pair (A_b = sum_b w x, W_b = sum_b w), linearised ratio-estimator variance:
///   se^2 = sum_b (A_b - R_c W_b)^2 / (M (M - 1) Wbar^2),  Wbar = mean_b W_b,
/// with R_c the ratio over complete blocks. With unit weights this is s.d.(block means)/sqrt(M).
/// The blocking analysis applies this at every level: it runs on the linearised residuals
/// z_b = (A_b - R_c W_b) / Wbar, whose mean is the error of R to first order. The effective
/// sample count compares with the per-sample residuals (a_s - R w_s) / wbar_s.
class BlockAverager {
 public:
  /// @param dimension number of quantities per sample (>= 1)
  /// @param min_block_count minimum number of complete blocks (>= 2); see class comment
  explicit BlockAverager(std::size_t dimension = 1,
                         std::size_t min_block_count = kDefaultBlocks);

  /// Default min_block_count (the scene key output.blocks).
  static constexpr std::size_t kDefaultBlocks = 128;

  /// One sample of a scalar averager (dimension 1).
  void add(double value, double weight = 1.0);
  /// One sample, unit weights. values.size() == dimension().
  void add(std::span<const double> values);
  /// One sample with per-component weights (>= 0). Components with weight 0 are ignored (their
  /// value may be NaN).
  void add(std::span<const double> values, std::span<const double> weights);
  /// One sample given directly as sums: component k contributes numerators[k] to sum(w x) and
  /// weights[k] to sum(w). Unlike add(), a sample with weight 0 and a non-zero numerator still
  /// counts (e.g. elapsed time with no events in a rate estimate N dt / n).
  void add_sums(std::span<const double> numerators, std::span<const double> weights);
  /// Scalar form of add_sums (dimension 1).
  void add_sums(double numerator, double weight);

  [[nodiscard]] std::size_t dimension() const { return dimension_; }
  [[nodiscard]] std::size_t min_block_count() const { return min_blocks_; }
  [[nodiscard]] std::size_t samples() const { return samples_; }
  [[nodiscard]] std::size_t block_size() const { return block_size_; }
  [[nodiscard]] std::size_t complete_blocks() const { return complete_; }
  /// Sum of the weights of component k over all samples (e.g. the number of time origins).
  [[nodiscard]] double total_weight(std::size_t k = 0) const { return total_w_[k]; }

  /// Estimate of component k (see class comment).
  [[nodiscard]] Estimate estimate(std::size_t k = 0) const;
  /// Estimates of all components.
  [[nodiscard]] std::vector<Estimate> estimates() const;
  /// Ratio value of component k in each complete block (NaN where the block's weight is 0).
  [[nodiscard]] std::vector<double> block_values(std::size_t k = 0) const;

 private:
  void accumulate(std::size_t k, double numerator, double weight);
  void close_block();

  std::size_t dimension_;
  std::size_t min_blocks_;
  std::size_t samples_ = 0;
  std::size_t block_size_ = 1;
  std::size_t complete_ = 0;
  std::size_t current_samples_ = 0;
  std::vector<double> block_wx_;  ///< complete blocks, [block * dimension + k]
  std::vector<double> block_w_;
  std::vector<double> current_wx_;
  std::vector<double> current_w_;
  std::vector<double> total_wx_;
  std::vector<double> total_w_;
  /// Per-sample second moments of (numerator a, weight w): sum a^2, sum a w, sum w^2.
  std::vector<double> total_aa_;
  std::vector<double> total_aw_;
  std::vector<double> total_ww_;
};

/// Block estimate of the mean of a stored series with exactly `block_count` equal blocks
/// (floor(n / block_count) samples each; the first n mod block_count samples are dropped).
/// Returns {mean of the used samples, s.d.(block means) / sqrt(block_count)}.
/// Throws std::invalid_argument when block_count < 2 or the series is shorter than block_count.
[[nodiscard]] Estimate block_estimate(std::span<const double> series, std::size_t block_count);

}  // namespace granular::core::observables
