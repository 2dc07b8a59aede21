#pragma once
/// @file block_averager.hpp
/// Block averaging for correlated time series (Flyvbjerg & Petersen 1989, J. Chem. Phys. 91, 461):
/// the series is cut into contiguous blocks long compared with its correlation time, and the
/// standard error of the mean is estimated from the scatter of the block means.
#include <cstddef>
#include <span>
#include <vector>

namespace granular::core::observables {

/// A mean with its standard error. `error` is NaN when it cannot be estimated (fewer than two
/// blocks); `mean` is NaN when no sample carried weight.
struct Estimate {
  double mean = 0.0;
  double error = 0.0;
};

/// Streaming block averager for a vector of `dimension` weighted quantities.
///
/// Each call to add() is one sample. Samples are summed into blocks of `block_size()` samples.
/// The block size starts at 1 and doubles (adjacent blocks are merged pairwise) whenever the
/// number of complete blocks reaches 2 * min_block_count, so memory stays bounded and, once at
/// least min_block_count samples have arrived, the error estimate always uses between
/// min_block_count and 2 * min_block_count - 1 complete blocks of equal size.
///
/// Weighted (ratio) estimates: component k of a sample contributes value x_k with weight w_k
/// (e.g. a layer mean with the layer's particle count as weight; weight 0 = "not present").
/// The estimate is R = sum(w x) / sum(w) over all samples (complete blocks and the trailing
/// partial block). Its standard error uses the complete blocks b = 1..M as independent draws of
/// the pair (A_b = sum_b w x, W_b = sum_b w), linearised ratio-estimator variance:
///   se^2 = sum_b (A_b - R_c W_b)^2 / (M (M - 1) Wbar^2),  Wbar = mean_b W_b,
/// with R_c the ratio over complete blocks. With unit weights this is s.d.(block means)/sqrt(M).
class BlockAverager {
 public:
  /// @param dimension number of quantities per sample (>= 1)
  /// @param min_block_count minimum number of complete blocks (>= 2); see class comment
  explicit BlockAverager(std::size_t dimension = 1, std::size_t min_block_count = 20);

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
};

/// Block estimate of the mean of a stored series with exactly `block_count` equal blocks
/// (floor(n / block_count) samples each; the first n mod block_count samples are dropped).
/// Returns {mean of the used samples, s.d.(block means) / sqrt(block_count)}.
/// Throws std::invalid_argument when block_count < 2 or the series is shorter than block_count.
[[nodiscard]] Estimate block_estimate(std::span<const double> series, std::size_t block_count);

}  // namespace granular::core::observables
