#pragma once
/// @file statistics.hpp
/// Steady-state averages with standard errors from block averaging (Flyvbjerg & Petersen 1989):
/// the series is split into B contiguous blocks, and the error of the mean is the standard
/// deviation of the block means over sqrt(B). Valid when a block is longer than the
/// autocorrelation time of the series.
#include <vector>

namespace granular::compare {

struct MeanError {
  double mean = 0.0;
  double error = 0.0;  ///< standard error of the mean (0 when fewer than 2 blocks)
  int blocks = 0;
};

/// Block-averaged mean and standard error of a time series with `blocks` equal blocks (the
/// first n mod blocks samples are dropped so blocks are equal). Fewer samples than blocks:
/// each sample is its own block.
MeanError block_average(const std::vector<double>& series, int blocks);

}  // namespace granular::compare
