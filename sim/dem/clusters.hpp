#pragma once
/// @file clusters.hpp
/// Clusters of particles in contact (paper Sec. IV A, Fig. 9): connected components of the
/// contact graph, their size distribution, their shape from the gyration tensor, and (as an
/// Observer) their lifetimes.
///
/// Shape: with the cluster's positions made continuous across periodic and LE images by walking
/// its contacts, G = (1/n) sum (r - r_mean)(r - r_mean)^T with eigenvalues l1 <= l2 <= l3.
/// Chain-likeness is the relative shape anisotropy (Theodorou & Suter 1985)
///   kappa2 = 1 - 3 (l1 l2 + l2 l3 + l3 l1) / (l1 + l2 + l3)^2,
/// 1 for a straight chain, 1/4 for a flat disc-like (planar symmetric) cluster, 0 for a
/// spherically symmetric one; plus the elongation l3/l2 and flatness l2/l1 (0 if l1 = 0).
#include <cstdint>
#include <utility>
#include <vector>

#include "sim/core/observer.hpp"
#include "sim/core/state.hpp"
#include "sim/core/vec.hpp"

namespace granular::dem {

using ContactPair = std::pair<std::int32_t, std::int32_t>;

struct ClusterShape {
  std::size_t size = 0;
  core::Vec3 eigenvalues = core::Vec3::Zero();  ///< of the gyration tensor, ascending [sigma^2]
  double kappa2 = 0.0;                          ///< relative shape anisotropy
  double radius_of_gyration = 0.0;              ///< sqrt(l1 + l2 + l3) [sigma]
};

struct ClusterAnalysis {
  std::vector<std::int32_t> label;          ///< cluster index per particle
  std::vector<std::vector<std::int32_t>> members;  ///< per cluster (singletons included)
  std::vector<ClusterShape> shapes;         ///< per cluster
  std::vector<std::int64_t> size_count;     ///< size_count[s] = clusters of size s
};

/// Contacts (overlapping pairs, r < sigma = 1) of a synchronised state, LE-aware, via the
/// neighbour-list builder.
[[nodiscard]] std::vector<ContactPair> contacts_of(const core::ParticleState& s);

/// Connected components of the contact graph over n particles and their shapes. Positions and
/// box come from `s` (reduced units); contacts are pairs of particle indices.
[[nodiscard]] ClusterAnalysis analyse_clusters(const core::ParticleState& s,
                                               const std::vector<ContactPair>& contacts);

/// Observer: at each sample, finds the clusters of the state and accumulates the size
/// distribution, the mean kappa2 per size, and cluster lifetimes. A cluster continues from one
/// sample to the next when it shares at least half of its members with a cluster of the previous
/// sample and that one shares at least half of its members with it; a lifetime is the time
/// between the first and the last sample a cluster (of size >= 2) was seen, plus one sample
/// interval (so a cluster seen once lives one interval: lifetimes are resolved to the interval).
class ClusterObserver final : public core::Observer {
 public:
  void on_sample(const core::Sample& s) override;

  [[nodiscard]] const std::vector<std::int64_t>& size_count() const { return size_count_; }
  /// Mean kappa2 of clusters of each size (index = size; 0 where none).
  [[nodiscard]] std::vector<double> mean_kappa2() const;
  [[nodiscard]] const std::vector<double>& lifetimes() const { return lifetimes_; }
  /// Per sample: the mean size of the clusters of 2 or more particles (1 when there are none).
  [[nodiscard]] const std::vector<double>& mean_size_series() const { return mean_size_; }
  /// Per sample with a cluster of 3 or more: their mean kappa2.
  [[nodiscard]] const std::vector<double>& kappa2_series() const { return kappa2_; }
  [[nodiscard]] std::int64_t samples() const { return samples_; }

 private:
  std::vector<std::int64_t> size_count_;
  std::vector<double> kappa2_sum_;
  std::vector<double> lifetimes_;
  std::vector<double> mean_size_, kappa2_;
  std::vector<std::int32_t> prev_label_;
  std::vector<std::size_t> prev_size_;
  std::vector<double> prev_birth_;
  double prev_time_ = 0.0;
  double interval_ = 0.0;
  std::int64_t samples_ = 0;
};

}  // namespace granular::dem
