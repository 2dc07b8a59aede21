// Tier T0 (unit): Q_l bond order, bond search with Lees-Edwards minimum images.
#include "sim/core/observables/bond_order.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "sim/core/observables/periodic_geometry.hpp"

namespace granular::core::observables {
namespace {

std::vector<Vec3> cuboctahedron() {
  std::vector<Vec3> v;
  for (int s1 : {-1, 1}) {
    for (int s2 : {-1, 1}) {
      v.emplace_back(s1, s2, 0);
      v.emplace_back(s1, 0, s2);
      v.emplace_back(0, s1, s2);
    }
  }
  return v;
}

std::vector<Vec3> hcp_shell() {
  std::vector<Vec3> v;
  for (int k = 0; k < 6; ++k) {
    const double a = k * M_PI / 3.0;
    v.emplace_back(std::cos(a), std::sin(a), 0.0);
  }
  const double h = std::sqrt(2.0 / 3.0);  // half of c = sqrt(8/3) for unit spacing
  const double r = 1.0 / std::sqrt(3.0);
  for (double sz : {-1.0, 1.0}) {
    for (int k = 0; k < 3; ++k) {
      const double a = M_PI / 6.0 + k * 2.0 * M_PI / 3.0;  // same (x, y) above and below: HCP
      v.emplace_back(r * std::cos(a), r * std::sin(a), sz * h);
    }
  }
  return v;
}

std::vector<Vec3> bcc8() {
  std::vector<Vec3> v;
  for (int a : {-1, 1})
    for (int b : {-1, 1})
      for (int c : {-1, 1}) v.emplace_back(a, b, c);
  return v;
}

std::vector<Vec3> simple_cubic() {
  return {Vec3(1, 0, 0),  Vec3(-1, 0, 0), Vec3(0, 1, 0),
          Vec3(0, -1, 0), Vec3(0, 0, 1),  Vec3(0, 0, -1)};
}

std::vector<Vec3> icosahedron() {
  const double g = 0.5 * (1.0 + std::sqrt(5.0));
  std::vector<Vec3> v;
  for (double s1 : {-1.0, 1.0})
    for (double s2 : {-1.0, 1.0}) {
      v.emplace_back(0, s1, s2 * g);
      v.emplace_back(s1, s2 * g, 0);
      v.emplace_back(s2 * g, 0, s1);
    }
  return v;
}

// THEORY.md 1.9 lists the lattice values to 4 decimals: tolerance = half a unit of the last
// printed digit.
constexpr double kTableRounding = 5e-5;

TEST(BondOrder, IdealClusterValuesQ6AndQ4) {
  EXPECT_NEAR(bond_order(cuboctahedron(), 6).q, 0.5745, kTableRounding);
  EXPECT_NEAR(bond_order(hcp_shell(), 6).q, 0.4848, kTableRounding);
  EXPECT_NEAR(bond_order(bcc8(), 6).q, 0.6285, kTableRounding);
  EXPECT_NEAR(bond_order(simple_cubic(), 6).q, 0.3536, kTableRounding);
  EXPECT_NEAR(bond_order(icosahedron(), 6).q, 0.6633, kTableRounding);
  EXPECT_NEAR(bond_order(cuboctahedron(), 4).q, 0.1909, kTableRounding);
  EXPECT_NEAR(bond_order(hcp_shell(), 4).q, 0.0972, kTableRounding);
  EXPECT_NEAR(bond_order(bcc8(), 4).q, 0.5092, kTableRounding);
  EXPECT_NEAR(bond_order(simple_cubic(), 4).q, 0.7638, kTableRounding);
  EXPECT_NEAR(bond_order(icosahedron(), 4).q, 0.0, 1e-12);  // exact zero up to rounding
  // Q6 sqrt(N_b) definition.
  const BondOrder f = bond_order(cuboctahedron(), 6);
  EXPECT_EQ(f.bonds, 12u);
  EXPECT_NEAR(f.q_sqrt_nb, f.q * std::sqrt(12.0), 1e-14);
}

TEST(BondOrder, RotationInvariantAndScaleFree) {
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> g;
  const Eigen::Quaterniond qrot(g(rng), g(rng), g(rng), g(rng));
  const Mat3 rot = qrot.normalized().toRotationMatrix();
  std::vector<Vec3> v = cuboctahedron();
  const double q0 = bond_order(v, 6).q;
  for (Vec3& r : v) r = 3.7 * (rot * r);
  // Q_l is rotation invariant; the only difference is floating-point rounding (~1e-15).
  EXPECT_NEAR(bond_order(v, 6).q, q0, 1e-12);
}

TEST(BondOrder, SingleBondAndNoBond) {
  // One bond: |Ybar_lm|^2 summed over m is (2l+1)/(4 pi) (addition theorem), so Q_l = 1.
  EXPECT_NEAR(bond_order(std::vector<Vec3>{Vec3(0.3, -0.2, 0.9)}, 6).q, 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(bond_order(std::vector<Vec3>{}, 6).q));
}

TEST(BondOrder, RandomBondsFollowChiSquared13) {
  // Uncorrelated bonds: N_b Q6^2 ~ chi^2_13 / 13 for large N_b (THEORY.md 1.9), so
  // E[N_b Q6^2] = 1 exactly and Q6 sqrt(N_b) has s.d. sqrt(1 - (E chi_13)^2 / 13) = 0.19417
  // (1/sqrt(26) = 0.196 is its delta-method approximation).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  constexpr int kRealisations = 3000;
  constexpr int kBonds = 100;
  std::vector<double> x(kRealisations);
  std::vector<Vec3> b(kBonds);
  for (int r = 0; r < kRealisations; ++r) {
    for (Vec3& v : b) v = Vec3(g(rng), g(rng), g(rng));  // isotropic directions
    x[static_cast<std::size_t>(r)] = bond_order(b, 6).q_sqrt_nb;
  }
  double s1 = 0.0;
  double s2 = 0.0;
  for (double v : x) {
    s1 += v;
    s2 += v * v;
  }
  const double mean_sq = s2 / kRealisations;
  const double mean = s1 / kRealisations;
  const double sd = std::sqrt(mean_sq - mean * mean);
  // mean of N_b Q6^2: variance of chi^2_13/13 is 2/13, so its standard error is
  // sqrt(2/13/3000) = 0.0072; allow 4 standard errors.
  EXPECT_NEAR(mean_sq, 1.0, 4.0 * std::sqrt(2.0 / 13.0 / kRealisations));
  // sample s.d.: standard error ~ sd / sqrt(2 R) = 0.0025 (near-Gaussian); allow 4 of them.
  EXPECT_NEAR(sd, 0.19417, 4.0 * 0.19417 / std::sqrt(2.0 * kRealisations));
}

Box cubic_box(double l, double offset = 0.0) {
  Box b;
  b.length = Vec3(l, l, l);
  b.le_offset = offset;
  return b;
}

std::vector<Vec3> fcc_crystal(int cells, double a) {
  const std::vector<Vec3> basis = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5),
                                   Vec3(0, 0.5, 0.5)};
  std::vector<Vec3> x;
  const double half = 0.5 * cells * a;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const Vec3& s : basis) x.push_back(a * (Vec3(i, j, k) + s) - Vec3::Constant(half));
  return x;
}

// Two grains beside opposite walls are one diameter apart through the periodic z face of an
// unbounded box, and Lz - 1 apart between walls: a bond only in the first case, for the cell
// search and its brute-force twin alike.
TEST(BondOrder, NoBondsThroughTheWallsOfABoundedBox) {
  Box box;
  box.length = Vec3(6.0, 6.0, 6.0);
  const std::vector<Vec3> x = {Vec3(0.0, 0.0, -2.5), Vec3(0.0, 0.0, 2.5)};
  EXPECT_EQ(find_bonds(x, box).size(), 1u);
  EXPECT_EQ(find_bonds_brute_force(x, box).size(), 1u);
  box.bounded = true;
  EXPECT_TRUE(find_bonds(x, box).empty());
  EXPECT_TRUE(find_bonds_brute_force(x, box).empty());
}

TEST(BondOrder, PeriodicFccCrystalInBox) {
  const double a = std::sqrt(2.0);  // nearest-neighbour distance 1; second shell at 1.414 > r_c
  const int cells = 4;
  const std::vector<Vec3> x = fcc_crystal(cells, a);
  const double q_ref = bond_order(cuboctahedron(), 6).q;
  // LE offsets that are lattice translations along x (0 and 3a) keep the crystal perfect.
  for (double offset : {0.0, 3.0 * a}) {
    const Box box = cubic_box(cells * a, offset);
    const std::vector<Bond> bonds = find_bonds(x, box, kDefaultBondCutoff);
    EXPECT_EQ(bonds.size(), 6 * x.size());  // 12 neighbours each, each bond once
    for (const Bond& b : bonds) EXPECT_NEAR(b.r.norm(), 1.0, 1e-12);
    const BondOrder bo = bond_order(std::span<const Bond>(bonds), 6);
    EXPECT_NEAR(bo.q, q_ref, 1e-12);  // every bond is a cuboctahedron direction: rounding only
    EXPECT_NEAR(bo.q_sqrt_nb, q_ref * std::sqrt(6.0 * x.size()), 1e-9);
    // A slab holding half the box has the same perfect order.
    const auto slab = bonds_in_slab(bonds, x, box, -0.25 * cells * a, 0.25 * cells * a);
    EXPECT_NEAR(static_cast<double>(slab.size()), 0.5 * bonds.size(), 0.05 * bonds.size());
    EXPECT_NEAR(bond_order(std::span<const Bond>(slab), 6).q, q_ref, 1e-12);
  }
}

TEST(BondOrder, LeesEdwardsImageAcrossGradientFace) {
  Box box;
  box.length = Vec3(6.0, 5.0, 8.0);
  box.le_offset = 2.3;
  // j sits just above the bottom face; its image displaced by +Lz is shifted by +offset in x.
  const Vec3 xi(1.0, 0.5, 3.7);
  const Vec3 xj = fold_into_box(Vec3(1.0 + 0.2 - 2.3, 0.5, 3.7 + 0.5 - 8.0), box);
  const std::vector<Vec3> x = {xi, xj};
  const auto bonds = find_bonds(x, box, 1.2);
  ASSERT_EQ(bonds.size(), 1u);
  EXPECT_NEAR((bonds[0].r - Vec3(0.2, 0.0, 0.5)).norm(), 0.0, 1e-12);
  // Without the shift the pair would be 2.3 apart along x: no bond.
  box.le_offset = 0.0;
  EXPECT_TRUE(find_bonds(x, box, 1.2).empty());
}

void expect_same_bonds(const std::vector<Bond>& a, const std::vector<Bond>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].i, b[k].i);
    ASSERT_EQ(a[k].j, b[k].j);
    ASSERT_LT((a[k].r - b[k].r).norm(), 1e-12);  // same image, rounding only
  }
}

TEST(BondOrder, CellListMatchesBruteForceWithLeesEdwards) {
  std::mt19937_64 rng(99);
  // Boxes with many cells, with only 2 (or 1) cells along an axis, and LE offsets.
  const std::vector<Box> boxes = [] {
    std::vector<Box> v;
    Box b;
    b.length = Vec3(9.3, 7.1, 11.7);
    b.le_offset = 3.77;
    v.push_back(b);
    b.length = Vec3(2.5, 3.0, 2.41);
    b.le_offset = 1.9;
    v.push_back(b);
    b.length = Vec3(4.0, 2.4, 6.5);
    b.le_offset = 0.0;
    v.push_back(b);
    return v;
  }();
  for (const Box& box : boxes) {
    std::uniform_real_distribution<double> ux(-0.5 * box.length[0], 0.5 * box.length[0]);
    std::uniform_real_distribution<double> uy(-0.5 * box.length[1], 0.5 * box.length[1]);
    std::uniform_real_distribution<double> uz(-0.5 * box.length[2], 0.5 * box.length[2]);
    std::vector<Vec3> x(600);
    for (Vec3& p : x) p = Vec3(ux(rng), uy(rng), uz(rng));
    expect_same_bonds(find_bonds(x, box, 1.2), find_bonds_brute_force(x, box, 1.2));
  }
}

TEST(BondOrder, IdealGasBondsAreUncorrelated) {
  // Poisson points: any two bonds share at most one particle, and given the shared particle the
  // other ends are independent and uniform in its ball, so E[N_b Q6^2] = 1 as for random bonds.
  std::mt19937_64 rng(314);
  const Box box = cubic_box(10.0, 4.1);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  constexpr int kConfigs = 300;
  double s2 = 0.0;
  for (int c = 0; c < kConfigs; ++c) {
    std::vector<Vec3> x(300);
    for (Vec3& p : x) p = Vec3(u(rng), u(rng), u(rng));
    const auto bonds = find_bonds(x, box, 1.2);
    const double v = bond_order(std::span<const Bond>(bonds), 6).q_sqrt_nb;
    s2 += v * v;
  }
  // As above, the mean of chi^2_13/13 over 300 draws has standard error sqrt(2/13/300) = 0.023;
  // allow 4 standard errors.
  EXPECT_NEAR(s2 / kConfigs, 1.0, 4.0 * std::sqrt(2.0 / 13.0 / kConfigs));
}

TEST(BondOrder, PooledSlabsEqualTheirUnion) {
  // Q6 of the bonds of two adjacent slabs pooled from the observer's per-slab records must equal
  // Q6 of the bonds of the slab that covers both: the pooled average only reweights each
  // slab's bond average of Y_6m by its N_b. Rounding only, so 1e-12.
  std::mt19937_64 rng(2718);
  Box box = cubic_box(10.0, 0.0);
  box.bounded = true;
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Vec3> x(600);
  for (Vec3& p : x) p = Vec3(u(rng), u(rng), u(rng));
  ParticleState state;
  state.box = box;
  state.x = x;
  BondOrderOptions opt;
  opt.degrees = {4, 6};
  opt.production_only = false;
  opt.slabs = {{-5.0, -1.0}, {-1.0, 2.5}, {-5.0, 2.5}};
  BondOrderObserver obs(opt);
  const BondOrderSample s = obs.add(state);
  const std::vector<std::size_t> parts = {1, 2};  // regions: 0 whole box, then the slabs
  for (std::size_t d = 0; d < 2; ++d) {
    const BondOrder pooled = pooled_bond_order(s, parts, d, 2);
    EXPECT_EQ(pooled.bonds, s.bonds[3]);
    EXPECT_EQ(pooled.l, opt.degrees[d]);
    EXPECT_NEAR(pooled.q, s.q[3 * 2 + d], 1e-12);
    EXPECT_NEAR(pooled.q_sqrt_nb, s.q_sqrt_nb[3 * 2 + d], 1e-10);
  }
  const std::vector<std::size_t> bad = {5};
  EXPECT_THROW((void)pooled_bond_order(s, bad, 0, 2), std::out_of_range);
  EXPECT_TRUE(std::isnan(pooled_bond_order(s, {}, 1, 2).q));
}

TEST(BondOrder, TenThousandParticlesJitteredFccTimed) {
  // N = 10976 (14^3 cells x 4) near-FCC at phi ~ 0.55 with LE offset; cell list vs O(N^2) twin,
  // and the wall-clock time of one Q6 evaluation (printed, not asserted).
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.05);
  const double a = std::cbrt(4.0 * M_PI / 6.0 / 0.55);
  const int cells = 14;
  std::vector<Vec3> x = fcc_crystal(cells, a);
  Box box = cubic_box(cells * a, 7.31);
  for (Vec3& p : x) p = fold_into_box(p + Vec3(g(rng), g(rng), g(rng)), box);
  const auto t0 = std::chrono::steady_clock::now();
  const auto bonds = find_bonds(x, box, 1.2);
  const auto t1 = std::chrono::steady_clock::now();
  const BondOrder bo = bond_order(std::span<const Bond>(bonds), 6);
  const auto t2 = std::chrono::steady_clock::now();
  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  std::printf("N=%zu bonds=%zu find_bonds %.1f ms, Q6 %.1f ms, Q6=%.4f\n", x.size(), bonds.size(),
              ms(t1 - t0), ms(t2 - t1), bo.q);
  expect_same_bonds(bonds, find_bonds_brute_force(x, box, 1.2));
  // Small thermal jitter (0.05 sigma) keeps the order close to perfect FCC (0.5745) but below it.
  EXPECT_GT(bo.q, 0.45);
  EXPECT_LT(bo.q, 0.5745);
}

}  // namespace
}  // namespace granular::core::observables

namespace granular::core::observables {
namespace {

TEST(BondOrder, FastHarmonicsMatchBoostSphericalHarmonic) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  std::vector<Vec3> dirs = {Vec3(0, 0, 1), Vec3(0, 0, -2), Vec3(1, 0, 0), Vec3(-1, -1e-9, 0)};
  for (int k = 0; k < 200; ++k) dirs.emplace_back(g(rng), g(rng), g(rng));
  for (int l : {0, 1, 4, 6, 8}) {
    for (const Vec3& r : dirs) {
      const auto y = spherical_harmonics_nonnegative_m(l, r);
      for (int m = 0; m <= l; ++m) {
        // Same function by two routes; |Y| <= 1.3 for l <= 8, so 1e-12 is rounding.
        EXPECT_LT(std::abs(y[static_cast<std::size_t>(m)] - spherical_harmonic_reference(l, m, r)),
                  1e-12)
            << "l=" << l << " m=" << m;
      }
    }
  }
}

}  // namespace
}  // namespace granular::core::observables
