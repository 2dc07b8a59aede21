#include "sim/dem/clusters.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/pending/disjoint_sets.hpp>
#include <cmath>
#include <map>
#include <queue>

#include "sim/dem/neighbour_list.hpp"

namespace granular::dem {
namespace {

LeBox box_of(const core::ParticleState& s) {
  LeBox b;
  b.length = {s.box.length[0], s.box.length[1], s.box.length[2]};
  b.shear_rate = s.box.shear_rate;
  const double lx = b.length[0];
  b.offset = s.box.le_offset - lx * std::floor(s.box.le_offset / lx + 0.5);
  return b;
}

/// Minimum-image vector from i to j.
core::Vec3 pair_vector(const core::ParticleState& s, const LeBox& b, const ImageShifts& sh,
                       std::size_t i, std::size_t j) {
  const core::Vec3 d = s.x[j] - s.x[i];
  const int c = minimum_image_code(d[0], d[1], d[2], b);
  return {d[0] + sh.x[c], d[1] + sh.y[c], d[2] + sh.z[c]};
}

}  // namespace

std::vector<ContactPair> contacts_of(const core::ParticleState& s) {
  const std::size_t n = s.size();
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = s.x[i][0];
    y[i] = s.x[i][1];
    z[i] = s.x[i][2];
  }
  const LeBox b = box_of(s);
  const auto nl = NeighbourList::build(x.data(), y.data(), z.data(), n, b, 1.0);
  std::vector<ContactPair> out;
  out.reserve(nl.pairs());
  for (std::size_t i = 0; i < n; ++i)
    for (auto p = nl.offsets[i]; p < nl.offsets[i + 1]; ++p)
      out.emplace_back(static_cast<std::int32_t>(i), nl.partner[p]);
  return out;
}

ClusterAnalysis analyse_clusters(const core::ParticleState& s,
                                 const std::vector<ContactPair>& contacts) {
  const std::size_t n = s.size();
  std::vector<std::size_t> rank(n), parent(n);
  boost::disjoint_sets<std::size_t*, std::size_t*> ds(rank.data(), parent.data());
  for (std::size_t i = 0; i < n; ++i) ds.make_set(i);
  for (const auto& [i, j] : contacts) ds.union_set(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
  ClusterAnalysis a;
  a.label.assign(n, -1);
  std::map<std::size_t, std::int32_t> root_label;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = ds.find_set(i);
    auto [it, fresh] = root_label.emplace(r, static_cast<std::int32_t>(a.members.size()));
    if (fresh) a.members.emplace_back();
    a.label[i] = it->second;
    a.members[static_cast<std::size_t>(it->second)].push_back(static_cast<std::int32_t>(i));
  }
  // Adjacency for the walk that makes cluster coordinates continuous.
  std::vector<std::vector<std::int32_t>> adj(n);
  for (const auto& [i, j] : contacts) {
    adj[static_cast<std::size_t>(i)].push_back(j);
    adj[static_cast<std::size_t>(j)].push_back(i);
  }
  const LeBox b = box_of(s);
  const ImageShifts sh = ImageShifts::make(b);
  std::vector<core::Vec3> pos(n, core::Vec3::Zero());
  std::vector<char> seen(n, 0);
  a.shapes.resize(a.members.size());
  for (std::size_t c = 0; c < a.members.size(); ++c) {
    const auto& m = a.members[c];
    ClusterShape& shape = a.shapes[c];
    shape.size = m.size();
    const auto root = static_cast<std::size_t>(m.front());
    std::queue<std::size_t> q;
    q.push(root);
    seen[root] = 1;
    pos[root] = s.x[root];
    while (!q.empty()) {
      const std::size_t i = q.front();
      q.pop();
      for (const auto j32 : adj[i]) {
        const auto j = static_cast<std::size_t>(j32);
        if (seen[j]) continue;
        seen[j] = 1;
        pos[j] = pos[i] + pair_vector(s, b, sh, i, j);
        q.push(j);
      }
    }
    core::Vec3 mean = core::Vec3::Zero();
    for (const auto i : m) mean += pos[static_cast<std::size_t>(i)];
    mean /= static_cast<double>(m.size());
    core::Mat3 g = core::Mat3::Zero();
    for (const auto i : m) {
      const core::Vec3 d = pos[static_cast<std::size_t>(i)] - mean;
      g += d * d.transpose();
    }
    g /= static_cast<double>(m.size());
    const Eigen::SelfAdjointEigenSolver<core::Mat3> es(g);
    shape.eigenvalues = es.eigenvalues().cwiseMax(0.0);
    const double l1 = shape.eigenvalues[0], l2 = shape.eigenvalues[1], l3 = shape.eigenvalues[2];
    const double tr = l1 + l2 + l3;
    shape.radius_of_gyration = std::sqrt(tr);
    shape.kappa2 = tr > 0.0 ? 1.0 - 3.0 * (l1 * l2 + l2 * l3 + l3 * l1) / (tr * tr) : 0.0;
    if (a.size_count.size() <= m.size()) a.size_count.resize(m.size() + 1, 0);
    ++a.size_count[m.size()];
  }
  return a;
}

void ClusterObserver::on_sample(const core::Sample& smp) {
  const auto& s = smp.state;
  const ClusterAnalysis a = analyse_clusters(s, contacts_of(s));
  if (size_count_.size() < a.size_count.size()) {
    size_count_.resize(a.size_count.size(), 0);
    kappa2_sum_.resize(a.size_count.size(), 0.0);
  }
  for (std::size_t k = 0; k < a.size_count.size(); ++k) size_count_[k] += a.size_count[k];
  for (const auto& sh : a.shapes) kappa2_sum_[sh.size] += sh.kappa2;
  double clusters = 0.0, members = 0.0, k2 = 0.0, chains = 0.0;
  for (std::size_t k = 2; k < a.size_count.size(); ++k) {
    clusters += static_cast<double>(a.size_count[k]);
    members += static_cast<double>(a.size_count[k]) * static_cast<double>(k);
  }
  for (const auto& sh : a.shapes)
    if (sh.size >= 3) {
      k2 += sh.kappa2;
      chains += 1.0;
    }
  mean_size_.push_back(clusters > 0.0 ? members / clusters : 1.0);
  if (chains > 0.0) kappa2_.push_back(k2 / chains);
  // Lifetimes: match clusters (size >= 2) with those of the previous sample.
  const std::size_t nc = a.members.size();
  std::vector<double> birth(nc, s.time);
  std::vector<char> continued_prev(prev_size_.size(), 0);
  if (samples_ > 0) {
    interval_ = s.time - prev_time_;
    for (std::size_t c = 0; c < nc; ++c) {
      const auto& m = a.members[c];
      if (m.size() < 2) continue;
      std::map<std::int32_t, std::size_t> shared;
      for (const auto i : m) ++shared[prev_label_[static_cast<std::size_t>(i)]];
      const auto best = std::max_element(shared.begin(), shared.end(), [](auto& x, auto& y) {
        return x.second < y.second;
      });
      const auto pc = static_cast<std::size_t>(best->first);
      if (prev_size_[pc] >= 2 && 2 * best->second >= m.size() && 2 * best->second >= prev_size_[pc]) {
        birth[c] = prev_birth_[pc];
        continued_prev[pc] = 1;
      }
    }
    for (std::size_t pc = 0; pc < prev_size_.size(); ++pc)
      if (prev_size_[pc] >= 2 && !continued_prev[pc])
        lifetimes_.push_back(prev_time_ - prev_birth_[pc] + interval_);
  }
  prev_label_ = a.label;
  prev_size_.resize(nc);
  for (std::size_t c = 0; c < nc; ++c) prev_size_[c] = a.members[c].size();
  prev_birth_ = birth;
  prev_time_ = s.time;
  ++samples_;
}

std::vector<double> ClusterObserver::mean_kappa2() const {
  std::vector<double> m(size_count_.size(), 0.0);
  for (std::size_t k = 0; k < m.size(); ++k)
    if (size_count_[k] > 0) m[k] = kappa2_sum_[k] / static_cast<double>(size_count_[k]);
  return m;
}

}  // namespace granular::dem
