/// Tier: unit. Wall geometry (sim/core/walls.hpp): the paper's site count, a periodic lattice,
/// displacements within their amplitudes, seeded and reproducible, and the volume that counts
/// in phi.
#include "sim/core/walls.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "sim/core/constants.hpp"

namespace granular::core {
namespace {

TEST(Walls, PaperFaceHas625SitesOnAPeriodicLattice) {
  const Wall w = make_wall(WallSpec{}, 25.0, 25.0, 30.0, -1, -0.5);
  ASSERT_EQ(w.sites.size(), 625U);
  EXPECT_DOUBLE_EQ(w.plane_z, -15.0);
  EXPECT_DOUBLE_EQ(w.backstop_contact_z(), -14.5);
  EXPECT_DOUBLE_EQ(w.velocity_x, -0.5);
  // Without jitter: sites at the cell centres of a 25 x 25 lattice, on the plane.
  for (const Vec3& s : w.sites) {
    EXPECT_NEAR(std::fmod(s[0] + 12.5, 1.0), 0.5, 1e-12);
    EXPECT_NEAR(std::fmod(s[1] + 12.5, 1.0), 0.5, 1e-12);
    EXPECT_DOUBLE_EQ(s[2], -15.0);
  }
  // The paper's phi counts the hemispheres: 625 pi/12.
  EXPECT_NEAR(w.wall_volume(), 625.0 * kPi / 12.0, 1e-9);
}

TEST(Walls, SpacingIsAdjustedToTheBoxAndJitterStaysWithinItsAmplitude) {
  WallSpec spec;
  spec.spacing = 1.1;
  spec.jitter_xy = 0.2;
  spec.jitter_z = 0.15;
  spec.seed = 9;
  const Wall top = make_wall(spec, 10.0, 7.0, 12.0, +1, 0.3);
  // round(10/1.1) = 9, round(7/1.1) = 6: spacings 10/9 and 7/6.
  ASSERT_EQ(top.sites.size(), 54U);
  const double ax = 10.0 / 9.0, ay = 7.0 / 6.0;
  for (std::size_t k = 0; k < top.sites.size(); ++k) {
    const Vec3& s = top.sites[k];
    const double ix = static_cast<double>(k % 9), iy = static_cast<double>(k / 9);
    double dx = s[0] - (-5.0 + (ix + 0.5) * ax);
    dx -= 10.0 * std::round(dx / 10.0);
    const double dy = s[1] - (-3.5 + (iy + 0.5) * ay);
    EXPECT_LE(std::abs(dx), 0.2 + 1e-12) << k;
    EXPECT_LE(std::abs(dy - 7.0 * std::round(dy / 7.0)), 0.2 + 1e-12) << k;
    // Towards the interior only: below the top plane, within jitter_z.
    EXPECT_LE(s[2], 6.0);
    EXPECT_GE(s[2], 6.0 - 0.15);
    EXPECT_GE(s[0], -5.0);
    EXPECT_LT(s[0], 5.0);
  }
}

TEST(Walls, SeededReproducibleAndDifferentPerSide) {
  WallSpec spec;
  spec.jitter_xy = 0.3;
  spec.jitter_z = 0.1;
  spec.seed = 4;
  const Wall a = make_wall(spec, 8.0, 8.0, 8.0, -1, 0.0);
  const Wall b = make_wall(spec, 8.0, 8.0, 8.0, -1, 0.0);
  const Wall top = make_wall(spec, 8.0, 8.0, 8.0, +1, 0.0);
  spec.seed = 5;
  const Wall c = make_wall(spec, 8.0, 8.0, 8.0, -1, 0.0);
  ASSERT_EQ(a.sites.size(), b.sites.size());
  int same_top = 0, same_seed5 = 0;
  for (std::size_t k = 0; k < a.sites.size(); ++k) {
    EXPECT_EQ(a.sites[k], b.sites[k]);
    same_top += a.sites[k][0] == top.sites[k][0];
    same_seed5 += a.sites[k][0] == c.sites[k][0];
  }
  EXPECT_EQ(same_top, 0);
  EXPECT_EQ(same_seed5, 0);
}

TEST(Walls, InvalidSpecsAreRefused) {
  WallSpec spec;
  spec.jitter_xy = 0.5;  // 2 x 0.5 = the spacing: neighbouring sites could cross
  EXPECT_THROW((void)make_wall(spec, 5.0, 5.0, 5.0, -1, 0.0), std::invalid_argument);
  spec = WallSpec{};
  spec.spacing = 0.0;
  EXPECT_THROW((void)make_wall(spec, 5.0, 5.0, 5.0, -1, 0.0), std::invalid_argument);
  EXPECT_THROW((void)make_wall(WallSpec{}, 5.0, 5.0, 5.0, 0, 0.0), std::invalid_argument);
  EXPECT_THROW((void)make_wall(WallSpec{}, 5.0, -1.0, 5.0, 1, 0.0), std::invalid_argument);
  EXPECT_THROW((void)make_wall(WallSpec{}, 5.0, 5.0, 5.0, 1, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace granular::core
