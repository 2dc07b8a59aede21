// Cluster analysis (unit): components, shapes of known geometries, LE crossing, lifetimes.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/dem/clusters.hpp"

namespace granular::dem {
namespace {

using core::Vec3;

core::ParticleState box_state(std::vector<Vec3> x, double shear = 0.0, double offset = 0.0) {
  core::ParticleState s;
  s.box.length = Vec3(10.0, 10.0, 10.0);
  s.box.shear_rate = shear;
  s.box.le_offset = offset;
  s.x = std::move(x);
  s.v.assign(s.x.size(), Vec3::Zero());
  return s;
}

TEST(Clusters, StraightChainAndTriangle) {
  // Chain of 5 along x (spacing 0.99: in contact), a triangle, and a singleton.
  std::vector<Vec3> x;
  for (int k = 0; k < 5; ++k) x.emplace_back(-3.0 + 0.99 * k, 0.0, 0.0);
  x.emplace_back(0.0, 3.0, 0.0);
  x.emplace_back(0.99, 3.0, 0.0);
  x.emplace_back(0.495, 3.0 + 0.99 * std::sqrt(3.0) / 2.0, 0.0);
  x.emplace_back(0.0, -3.0, -3.0);
  const auto s = box_state(x);
  const auto a = analyse_clusters(s, contacts_of(s));
  ASSERT_EQ(a.members.size(), 3u);
  ASSERT_GE(a.size_count.size(), 6u);
  EXPECT_EQ(a.size_count[5], 1);
  EXPECT_EQ(a.size_count[3], 1);
  EXPECT_EQ(a.size_count[1], 1);
  for (const auto& sh : a.shapes) {
    if (sh.size == 5) {
      EXPECT_NEAR(sh.kappa2, 1.0, 1e-12);  // collinear: l1 = l2 = 0
      // Rg^2 of 5 equally spaced points = 2 d^2.
      EXPECT_NEAR(sh.radius_of_gyration, std::sqrt(2.0) * 0.99, 1e-12);
    }
    if (sh.size == 3) {
      EXPECT_NEAR(sh.kappa2, 0.25, 1e-12);  // equilateral: l1 = 0, l2 = l3
    }
  }
}

TEST(Clusters, ChainAcrossLeesEdwardsBoundary) {
  // A vertical chain through z = +-Lz/2 with the LE offset 2.5: the part below is shifted.
  const double d = 2.5;
  std::vector<Vec3> x = {Vec3(0.0, 0.0, 4.0), Vec3(0.0, 0.0, 4.99),
                         Vec3(0.0 - d, 0.0, 5.98 - 10.0), Vec3(0.0 - d, 0.0, 6.97 - 10.0)};
  const auto s = box_state(x, 1.0, d);
  const auto a = analyse_clusters(s, contacts_of(s));
  ASSERT_EQ(a.members.size(), 1u);
  EXPECT_NEAR(a.shapes[0].kappa2, 1.0, 1e-12);  // straight once images are undone
}

TEST(Clusters, ObserverLifetimes) {
  ClusterObserver obs;
  std::vector<Vec3> pair = {Vec3(0, 0, 0), Vec3(0.99, 0, 0), Vec3(3, 3, 3)};
  std::vector<Vec3> apart = {Vec3(0, 0, 0), Vec3(2.0, 0, 0), Vec3(3, 3, 3)};
  for (int k = 0; k < 4; ++k) {  // in contact at t = 0, 1, 2; apart at t = 3
    auto s = box_state(k < 3 ? pair : apart);
    s.time = k;
    obs.on_sample(core::Sample{s});
  }
  ASSERT_EQ(obs.lifetimes().size(), 1u);
  EXPECT_DOUBLE_EQ(obs.lifetimes()[0], 3.0);  // first seen 0, last seen 2, + one interval
  EXPECT_EQ(obs.size_count()[2], 3);
}

}  // namespace
}  // namespace granular::dem
