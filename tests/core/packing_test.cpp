// Tier T0 (unit) and T1 (validation of the structure): the random placements of the initial
// state, periodic and between walls.
#include "sim/core/packing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/core/observables/bond_order.hpp"

namespace granular::core {
namespace {

Vec3 cube_for(std::size_t n, double phi) {
  const double edge = std::cbrt(static_cast<double>(n) * kPi / (6.0 * phi));
  return Vec3(edge, edge, edge);
}

double min_pair_distance(const std::vector<Vec3>& x, const Vec3& L, bool periodic_z) {
  double best = 1e300;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      Vec3 d = x[i] - x[j];
      for (int a = 0; a < (periodic_z ? 3 : 2); ++a) d[a] -= L[a] * std::round(d[a] / L[a]);
      best = std::min(best, d.norm());
    }
  return best;
}

/// Radial distribution function g(r) in bins of width dr up to r_max (periodic box).
std::vector<double> pair_correlation(const std::vector<Vec3>& x, const Vec3& L, double dr,
                                     double r_max) {
  std::vector<double> g(static_cast<std::size_t>(r_max / dr), 0.0);
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      Vec3 d = x[i] - x[j];
      for (int a = 0; a < 3; ++a) d[a] -= L[a] * std::round(d[a] / L[a]);
      const auto k = static_cast<std::size_t>(d.norm() / dr);
      if (k < g.size()) g[k] += 2.0;
    }
  const double rho = static_cast<double>(x.size()) / L.prod();
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double r0 = k * dr, r1 = r0 + dr;
    g[k] /= static_cast<double>(x.size()) * rho * 4.0 * kPi / 3.0 * (r1 * r1 * r1 - r0 * r0 * r0);
  }
  return g;
}

TEST(RandomSequentialAddition, PlacesWithoutOverlapAndIsSeeded) {
  const Vec3 L = cube_for(800, 0.25);
  std::mt19937_64 a(5), b(5);
  const auto x = random_sequential_positions(800, L, a);
  EXPECT_EQ(x, random_sequential_positions(800, L, b));
  ASSERT_EQ(x.size(), 800u);
  EXPECT_GE(min_pair_distance(x, L, true), 1.0);
}

TEST(RandomSequentialAddition, FillsASlabThinnerThanThreeCells) {
  // Between walls a narrow gap leaves a slab under 2 sigma for the centres (periodic in the
  // placement): fewer than 3 cells along z, each visited once.
  const Vec3 L(10.0, 10.0, 1.8);
  std::mt19937_64 rng(8);
  const auto x = random_sequential_positions(40, L, rng);
  ASSERT_EQ(x.size(), 40u);
  EXPECT_GE(min_pair_distance(x, L, true), 1.0);
}

TEST(RandomSequentialAddition, JamsWithAClearError) {
  const Vec3 L = cube_for(500, 0.45);
  std::mt19937_64 rng(1);
  EXPECT_THROW((void)random_sequential_positions(500, L, rng), SceneError);
}

TEST(RandomDensePacking, PeriodicAtPhi060HasNoOverlapAndNoLattice) {
  const std::size_t n = 3000;
  const Vec3 L = cube_for(n, 0.60);
  std::mt19937_64 rng(3);
  DensePackingReport rep;
  const auto x = random_dense_positions(n, {L, nullptr}, rng, {}, &rep);
  ASSERT_EQ(x.size(), n);
  const double dmin = min_pair_distance(x, L, true);
  EXPECT_GE(dmin, 1.0 + 1e-3 - 1e-12);  // clearance eps/2 with eps = 2e-3
  EXPECT_DOUBLE_EQ(dmin, rep.min_distance);
  // Q6 sqrt(N_b): about 1 for uncorrelated bonds (chi^2_13/13); a lattice or a crystal nucleus
  // gives tens (FCC: 0.5745 sqrt(6 N) ~ 90 here). A random packing's bonds are locally
  // correlated, so allow a few times the uncorrelated value.
  Box box;
  box.length = L;
  const auto bonds = observables::find_bonds(x, box);
  const auto q6 = observables::bond_order(std::span<const observables::Bond>(bonds));
  EXPECT_LT(q6.q_sqrt_nb, 5.0) << "N_b = " << q6.bonds;
  // Pair correlation of a dense random packing (Bernal; e.g. Torquato's random close
  // packings): a contact peak, a deep minimum near 1.4, the split second peak with its sharp
  // edge at r = 2 (three grains in a row), and g -> 1 beyond. An FCC at this phi has shells at
  // 1.07, 1.52 (where g must stay low here) and 1.86.
  const double dr = 0.05;
  const auto g = pair_correlation(x, L, dr, 3.0);
  auto at = [&](double r) { return g[static_cast<std::size_t>(r / dr)]; };
  EXPECT_GT(at(1.01), 3.0);
  EXPECT_LT(at(1.42), 0.8);
  EXPECT_LT(at(1.52), 0.8);
  EXPECT_GT(at(1.72), 1.1);
  EXPECT_GT(at(1.97), 1.3);
  EXPECT_LT(at(2.02), at(1.97) - 0.3);
  // Statistical scatter of g over one bin at r ~ 2.8 with N = 3000: ~0.03; the oscillation left
  // there is ~0.1.
  for (double r = 2.6; r < 2.95; r += dr) EXPECT_NEAR(at(r), 1.0, 0.2) << "r = " << r;
  EXPECT_EQ(rep.steps > 0, true);
}

TEST(RandomDensePacking, BetweenRoughWallsClearsGrainsWallParticlesAndBackstops) {
  // Half the paper's Fig. 14 gap: Lz = 10 sigma, 20 x 20 sigma faces, jittered wall particles.
  const Vec3 L(20.0, 20.0, 10.0);
  WallSpec spec;
  spec.jitter_xy = 0.1;
  spec.jitter_z = 0.1;
  spec.seed = 9;
  const std::vector<Wall> walls = {make_wall(spec, L[0], L[1], L[2], -1, 0.0),
                                   make_wall(spec, L[0], L[1], L[2], +1, 0.0)};
  const std::size_t n = 4100;  // phi = 0.589 counting the wall hemispheres, as Fig. 14
  std::mt19937_64 a(4), b(4);
  DensePackingReport rep;
  const auto x = random_dense_positions(n, {L, &walls}, a, {}, &rep);
  EXPECT_EQ(x, random_dense_positions(n, {L, &walls}, b));
  EXPECT_GE(min_pair_distance(x, L, false), 1.001 - 1e-12);
  double clear = 1e300;
  for (const Vec3& p : x) {
    for (const Wall& w : walls) {
      clear = std::min(clear, w.side * (w.backstop_contact_z() - p[2]));
      for (const Vec3& q : w.sites) {
        Vec3 d = p - q;
        for (int k = 0; k < 2; ++k) d[k] -= L[k] * std::round(d[k] / L[k]);
        clear = std::min(clear, d.norm() - 0.5 * (1.0 + w.diameter));
      }
    }
  }
  EXPECT_GE(clear, 1e-3 - 1e-12);
  EXPECT_DOUBLE_EQ(clear, rep.min_wall_clearance);
}

TEST(RandomDensePacking, SmallPeriodicBoxWithTwoCellsPerAxis) {
  // Edges of 2.5 sigma: two cells per axis, so a neighbour cell is also the cell on the other
  // side; every pair must still be seen exactly once per image.
  const Vec3 L(2.5, 2.5, 2.5);
  std::mt19937_64 rng(6);
  DensePackingReport rep;
  const auto x = random_dense_positions(12, {L, nullptr}, rng, {}, &rep);
  EXPECT_GE(min_pair_distance(x, L, true), 1.001 - 1e-12);  // phi = 0.40
  EXPECT_DOUBLE_EQ(min_pair_distance(x, L, true), rep.min_distance);
}

TEST(RandomDensePacking, AboveJammingGivesUpWithAClearError) {
  const Vec3 L = cube_for(500, 0.70);
  std::mt19937_64 rng(2);
  DensePackingOptions opt;
  opt.max_steps = 3000;
  try {
    (void)random_dense_positions(500, {L, nullptr}, rng, opt);
    ADD_FAILURE() << "phi = 0.70 packed without overlaps";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("about 0.64"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace granular::core
