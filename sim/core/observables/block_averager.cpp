#include "sim/core/observables/block_averager.hpp"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace granular::core::observables {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

BlockAverager::BlockAverager(std::size_t dimension, std::size_t min_block_count)
    : dimension_(dimension), min_blocks_(min_block_count) {
  if (dimension_ == 0) throw std::invalid_argument("BlockAverager: dimension must be >= 1");
  if (min_blocks_ < 2) throw std::invalid_argument("BlockAverager: min_block_count must be >= 2");
  block_wx_.reserve(2 * min_blocks_ * dimension_);
  block_w_.reserve(2 * min_blocks_ * dimension_);
  current_wx_.assign(dimension_, 0.0);
  current_w_.assign(dimension_, 0.0);
  total_wx_.assign(dimension_, 0.0);
  total_w_.assign(dimension_, 0.0);
  total_aa_.assign(dimension_, 0.0);
  total_aw_.assign(dimension_, 0.0);
  total_ww_.assign(dimension_, 0.0);
}

void BlockAverager::accumulate(std::size_t k, double numerator, double weight) {
  current_wx_[k] += numerator;
  current_w_[k] += weight;
  total_wx_[k] += numerator;
  total_w_[k] += weight;
  total_aa_[k] += numerator * numerator;
  total_aw_[k] += numerator * weight;
  total_ww_[k] += weight * weight;
}

void BlockAverager::add(double value, double weight) {
  if (dimension_ != 1) throw std::invalid_argument("BlockAverager::add(double): dimension != 1");
  add(std::span<const double>(&value, 1), std::span<const double>(&weight, 1));
}

void BlockAverager::add(std::span<const double> values) {
  if (values.size() != dimension_) {
    throw std::invalid_argument("BlockAverager::add: got " + std::to_string(values.size()) +
                                " values, dimension is " + std::to_string(dimension_));
  }
  for (std::size_t k = 0; k < dimension_; ++k) accumulate(k, values[k], 1.0);
  ++samples_;
  if (++current_samples_ == block_size_) close_block();
}

void BlockAverager::add(std::span<const double> values, std::span<const double> weights) {
  if (values.size() != dimension_ || weights.size() != dimension_) {
    throw std::invalid_argument("BlockAverager::add: sizes " + std::to_string(values.size()) + "/" +
                                std::to_string(weights.size()) + " != dimension " +
                                std::to_string(dimension_));
  }
  for (std::size_t k = 0; k < dimension_; ++k) {
    const double w = weights[k];
    if (w < 0.0) throw std::invalid_argument("BlockAverager::add: negative weight");
    if (w == 0.0) continue;
    accumulate(k, w * values[k], w);
  }
  ++samples_;
  if (++current_samples_ == block_size_) close_block();
}

void BlockAverager::add_sums(std::span<const double> numerators, std::span<const double> weights) {
  if (numerators.size() != dimension_ || weights.size() != dimension_) {
    throw std::invalid_argument("BlockAverager::add_sums: sizes != dimension " +
                                std::to_string(dimension_));
  }
  for (std::size_t k = 0; k < dimension_; ++k) {
    if (weights[k] < 0.0) throw std::invalid_argument("BlockAverager::add_sums: negative weight");
    accumulate(k, numerators[k], weights[k]);
  }
  ++samples_;
  if (++current_samples_ == block_size_) close_block();
}

void BlockAverager::add_sums(double numerator, double weight) {
  if (dimension_ != 1)
    throw std::invalid_argument("BlockAverager::add_sums(double): dimension != 1");
  add_sums(std::span<const double>(&numerator, 1), std::span<const double>(&weight, 1));
}

void BlockAverager::close_block() {
  block_wx_.insert(block_wx_.end(), current_wx_.begin(), current_wx_.end());
  block_w_.insert(block_w_.end(), current_w_.begin(), current_w_.end());
  ++complete_;
  current_samples_ = 0;
  std::fill(current_wx_.begin(), current_wx_.end(), 0.0);
  std::fill(current_w_.begin(), current_w_.end(), 0.0);
  if (complete_ == 2 * min_blocks_) {
    // Merge adjacent pairs: 2n blocks of size b -> n blocks of size 2b.
    for (std::size_t b = 0; b < min_blocks_; ++b) {
      for (std::size_t k = 0; k < dimension_; ++k) {
        block_wx_[b * dimension_ + k] =
            block_wx_[2 * b * dimension_ + k] + block_wx_[(2 * b + 1) * dimension_ + k];
        block_w_[b * dimension_ + k] =
            block_w_[2 * b * dimension_ + k] + block_w_[(2 * b + 1) * dimension_ + k];
      }
    }
    complete_ = min_blocks_;
    block_wx_.resize(complete_ * dimension_);
    block_w_.resize(complete_ * dimension_);
    block_size_ *= 2;
  }
}

Estimate BlockAverager::estimate(std::size_t k) const {
  if (k >= dimension_) throw std::out_of_range("BlockAverager::estimate: component out of range");
  Estimate e;
  e.mean = total_w_[k] > 0.0 ? total_wx_[k] / total_w_[k] : kNaN;
  e.error = kNaN;
  e.converged = false;
  const std::size_t m = complete_;
  if (m < 2) return e;
  double sum_a = 0.0;
  double sum_w = 0.0;
  for (std::size_t b = 0; b < m; ++b) {
    sum_a += block_wx_[b * dimension_ + k];
    sum_w += block_w_[b * dimension_ + k];
  }
  if (sum_w <= 0.0) return e;
  const double ratio = sum_a / sum_w;
  const double w_bar = sum_w / static_cast<double>(m);
  std::vector<double> z(m);
  for (std::size_t b = 0; b < m; ++b)
    z[b] = (block_wx_[b * dimension_ + k] - ratio * block_w_[b * dimension_ + k]) / w_bar;
  const Blocking an = blocking(z);
  e.error = an.error;
  e.converged = an.converged;
  // Per-sample residual variance, (1/N) sum_s (a_s - R w_s)^2 / wbar_s^2, about the overall R.
  const double n = static_cast<double>(samples_);
  const double r = e.mean;
  const double ws = total_w_[k] / n;
  const double var_s =
      (total_aa_[k] - 2.0 * r * total_aw_[k] + r * r * total_ww_[k]) / (n * ws * ws);
  if (an.error > 0.0 && var_s >= 0.0) e.effective_samples = var_s / (an.error * an.error);
  return e;
}

std::vector<Estimate> BlockAverager::estimates() const {
  std::vector<Estimate> out(dimension_);
  for (std::size_t k = 0; k < dimension_; ++k) out[k] = estimate(k);
  return out;
}

std::vector<double> BlockAverager::block_values(std::size_t k) const {
  if (k >= dimension_) throw std::out_of_range("BlockAverager::block_values: out of range");
  std::vector<double> out(complete_);
  for (std::size_t b = 0; b < complete_; ++b) {
    const double w = block_w_[b * dimension_ + k];
    out[b] = w > 0.0 ? block_wx_[b * dimension_ + k] / w : kNaN;
  }
  return out;
}

Blocking blocking(std::span<const double> values) {
  Blocking out;
  const std::size_t n = values.size();
  double sum = 0.0;
  for (double v : values) sum += v;
  out.mean = n > 0 ? sum / static_cast<double>(n) : kNaN;
  if (n < 2) return out;
  double s2 = 0.0;
  for (double v : values) s2 += (v - out.mean) * (v - out.mean);
  out.variance = s2 / static_cast<double>(n - 1);

  // Levels 0, 1, ... while at least two block means remain.
  std::vector<double> x(values.begin(), values.end());
  std::vector<double> ratio2_n;  // n_k (gamma_k / s_k^2)^2 per level
  std::size_t length = 1;
  while (x.size() >= 2) {
    const std::size_t nk = x.size();
    double mu = 0.0;
    for (double v : x) mu += v;
    mu /= static_cast<double>(nk);
    double var = 0.0;
    double gamma = 0.0;
    for (std::size_t i = 0; i < nk; ++i) {
      const double d = x[i] - mu;
      var += d * d;
      if (i + 1 < nk) gamma += d * (x[i + 1] - mu);
    }
    var /= static_cast<double>(nk);
    gamma /= static_cast<double>(nk);
    BlockingLevel lv;
    lv.block_length = length;
    lv.blocks = nk;
    lv.error = std::sqrt(var / static_cast<double>(nk - 1));
    lv.correlation = var > 0.0 ? gamma / var : 0.0;
    out.levels.push_back(lv);
    ratio2_n.push_back(static_cast<double>(nk) * lv.correlation * lv.correlation);
    // Next level: means of adjacent pairs (an odd last value is dropped).
    for (std::size_t i = 0; i + 1 < nk; i += 2) x[i / 2] = 0.5 * (x[i] + x[i + 1]);
    x.resize(nk / 2);
    length *= 2;
  }
  const std::size_t d = out.levels.size();
  double tail = 0.0;
  for (std::size_t j = d; j-- > 0;) {
    tail += ratio2_n[j];
    out.levels[j].statistic = tail;
    const boost::math::chi_squared chi2(static_cast<double>(d - j));
    out.levels[j].threshold = boost::math::quantile(chi2, 0.99);
  }
  out.level = d - 1;
  for (std::size_t j = 0; j < d; ++j) {
    if (out.levels[j].statistic < out.levels[j].threshold) {
      out.level = j;
      break;
    }
  }
  const BlockingLevel& chosen = out.levels[out.level];
  out.error = chosen.error * std::sqrt(1.0 + 2.0 * std::max(chosen.correlation, -0.25));
  // A constant series (e.g. the spin of smooth spheres) has an exact mean at any length.
  out.converged = out.levels[out.level].blocks >= kPlateauBlocks || out.variance == 0.0;
  return out;
}

Estimate blocking_estimate(std::span<const double> series) {
  const Blocking b = blocking(series);
  Estimate e;
  e.mean = b.mean;
  e.error = b.error;
  e.converged = b.converged;
  if (b.error > 0.0) e.effective_samples = b.variance / (b.error * b.error);
  return e;
}

Estimate block_estimate(std::span<const double> series, std::size_t block_count) {
  if (block_count < 2) throw std::invalid_argument("block_estimate: block_count must be >= 2");
  if (series.size() < block_count) {
    throw std::invalid_argument("block_estimate: series of " + std::to_string(series.size()) +
                                " samples is shorter than block_count " +
                                std::to_string(block_count));
  }
  const std::size_t per_block = series.size() / block_count;
  const std::size_t first = series.size() - per_block * block_count;
  std::vector<double> means(block_count, 0.0);
  for (std::size_t b = 0; b < block_count; ++b) {
    double s = 0.0;
    for (std::size_t i = 0; i < per_block; ++i) s += series[first + b * per_block + i];
    means[b] = s / static_cast<double>(per_block);
  }
  double mean = 0.0;
  for (double m : means) mean += m;
  mean /= static_cast<double>(block_count);
  double s2 = 0.0;
  for (double m : means) s2 += (m - mean) * (m - mean);
  const double n = static_cast<double>(block_count);
  return {mean, std::sqrt(s2 / (n * (n - 1.0)))};
}

}  // namespace granular::core::observables
