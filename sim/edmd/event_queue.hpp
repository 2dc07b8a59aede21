#pragma once
/// @file event_queue.hpp
/// Event queues keyed by particle: each particle owns exactly one pending event (its earliest
/// predicted collision or cell transit); the queue returns the particle with the smallest key.
///
/// TournamentQueue is a complete binary tree over the particles (each internal node holds the
/// winner of its two children), so update() and top() cost O(log N) and O(1), the memory is
/// 2 ints per particle, and ties are broken by the smaller particle index, which makes the event
/// order deterministic. ReferenceQueue is the slow, obviously correct twin used in tests: a linear
/// scan with the same tie-breaking rule.
#include <cstdint>
#include <limits>
#include <vector>

#include "sim/core/constants.hpp"

namespace granular::edmd {

class TournamentQueue {
 public:
  explicit TournamentQueue(std::size_t n = 0) { resize(n); }

  void resize(std::size_t n) {
    n_ = n;
    leaves_ = 1;
    while (leaves_ < n) leaves_ <<= 1;
    key_.assign(leaves_, core::kNever);
    tree_.assign(2 * leaves_, 0);
    for (std::size_t i = 0; i < leaves_; ++i) tree_[leaves_ + i] = static_cast<std::int32_t>(i);
    for (std::size_t node = leaves_ - 1; node >= 1; --node) tree_[node] = winner(node);
  }

  /// Sets the key of particle i and restores the tournament along i's path to the root.
  void update(std::size_t i, double key) {
    key_[i] = key;
    std::size_t node = (leaves_ + i) >> 1;
    const auto me = static_cast<std::int32_t>(i);
    while (node >= 1) {
      const std::int32_t w = winner(node);
      // Unchanged winner other than i: the subtree's winner and its key are unchanged, so no
      // ancestor can change either.
      if (tree_[node] == w && w != me) break;
      tree_[node] = w;
      node >>= 1;
    }
  }

  [[nodiscard]] std::size_t top() const { return static_cast<std::size_t>(tree_[1]); }
  [[nodiscard]] double top_key() const { return key_[tree_[1]]; }
  [[nodiscard]] double key(std::size_t i) const { return key_[i]; }
  [[nodiscard]] std::size_t size() const { return n_; }
  [[nodiscard]] std::size_t memory_bytes() const {
    return key_.capacity() * sizeof(double) + tree_.capacity() * sizeof(std::int32_t);
  }

 private:
  [[nodiscard]] std::int32_t winner(std::size_t node) const {
    const std::int32_t a = tree_[2 * node];
    const std::int32_t b = tree_[2 * node + 1];
    const double ka = key_[a];
    const double kb = key_[b];
    return (kb < ka) ? b : a;  // ties: a has the smaller index (left subtree)
  }

  std::size_t n_ = 0;
  std::size_t leaves_ = 1;
  std::vector<double> key_;
  std::vector<std::int32_t> tree_;
};

/// Slow twin of TournamentQueue: linear scan, smallest key, ties to the smallest index.
class ReferenceQueue {
 public:
  explicit ReferenceQueue(std::size_t n = 0) : key_(n, core::kNever) {}
  void resize(std::size_t n) { key_.assign(n, core::kNever); }
  void update(std::size_t i, double key) { key_[i] = key; }
  [[nodiscard]] std::size_t top() const {
    std::size_t best = 0;
    for (std::size_t i = 1; i < key_.size(); ++i)
      if (key_[i] < key_[best]) best = i;
    return best;
  }
  [[nodiscard]] double top_key() const { return key_[top()]; }
  [[nodiscard]] double key(std::size_t i) const { return key_[i]; }
  [[nodiscard]] std::size_t size() const { return key_.size(); }

 private:
  std::vector<double> key_;
};

}  // namespace granular::edmd
