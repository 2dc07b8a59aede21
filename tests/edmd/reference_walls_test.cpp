/// Tier: unit. The brute-force twin in bounded mode (walls of wall particles, backstops,
/// gravity): closed-form bounces, a head-on hit on a moving wall particle, and an elastic gas
/// between rough walls under gravity that conserves its mechanical energy and never leaks or
/// overlaps. This twin is the reference the event-driven engine's walls will be tested against.
///
/// Tolerances: closed-form event times are met to rounding of O(10) operations per bounce
/// (1e-12 relative per bounce, 1e-10 over the runs here); the energy of an elastic gas changes
/// only by rounding per collision, 1e-9 relative over 3000 collisions; overlaps and excursions
/// are tested at 1e-9 sigma, the precision of contact times of O(1) numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/core/walls.hpp"
#include "sim/edmd/reference_engine.hpp"

namespace granular::edmd {
namespace {

using core::Vec3;

core::ParticleState box_state(const Vec3& L) {
  core::ParticleState s;
  s.time = 0.0;
  s.box.length = L;
  return s;
}

void add_particle(core::ParticleState& s, const Vec3& x, const Vec3& v) {
  s.x.push_back(x);
  s.v.push_back(v);
  s.image.push_back(core::Int3::Zero());
  s.species.push_back(0);
}

core::Wall flat_wall(double lz, int side, double velocity) {
  core::Wall w;
  w.side = side;
  w.plane_z = 0.5 * side * lz;
  w.velocity_x = velocity;
  return w;  // no wall particles: the backstop alone
}

TEST(ReferenceWalls, FreeFallBouncesAtTheClosedFormTimes) {
  for (const double e : {1.0, 0.5}) {
    SCOPED_TRACE(e);
    core::ParticleState s = box_state(Vec3(8.0, 8.0, 10.0));
    add_particle(s, Vec3(0.0, 0.0, 2.0), Vec3(0.3, -0.2, 0.0));
    ReferenceBounds b;
    b.walls.push_back(flat_wall(10.0, -1, 0.0));
    b.gravity = Vec3(0.0, 0.0, -1.0);
    ReferenceEngine ref(s, b, e);
    // Drop from z = 2 to the contact height -4.5: t1 = sqrt(2 * 6.5 / g), then bounce k
    // leaves at e^k v1 and returns after 2 e^k v1 / g.
    const double t1 = std::sqrt(13.0), v1 = t1;
    double t = t1, v = v1;
    for (int k = 0; k < 8; ++k) {
      const ReferenceCollision c = ref.step();
      EXPECT_EQ(c.i, 0);
      EXPECT_EQ(c.j, -1);
      EXPECT_EQ(c.wall, 0);
      EXPECT_EQ(c.site, -1);
      EXPECT_NEAR(c.t, t, 1e-10 * t) << "bounce " << k;
      EXPECT_NEAR(ref.state().x[0][2], -4.5, 1e-9);
      EXPECT_NEAR(ref.state().v[0][2], e * v, 1e-9 * v) << "bounce " << k;
      // A smooth backstop keeps the horizontal motion.
      EXPECT_DOUBLE_EQ(ref.state().v[0][0], 0.3);
      v *= e;
      t += 2.0 * v;
    }
  }
}

TEST(ReferenceWalls, HeadOnHitOnAMovingWallParticle) {
  core::ParticleState s = box_state(Vec3(8.0, 8.0, 10.0));
  // Moves along x with the wall particle, so the hit is head-on along z.
  add_particle(s, Vec3(0.0, 0.0, -2.0), Vec3(0.5, 0.0, -1.0));
  core::Wall w = flat_wall(10.0, -1, 0.5);
  w.diameter = 1.0;
  w.sites.emplace_back(0.0, 0.0, -5.0);
  ReferenceBounds b;
  b.walls.push_back(w);
  ReferenceEngine ref(s, b, 0.8);
  const ReferenceCollision c = ref.step();
  EXPECT_EQ(c.wall, 0);
  EXPECT_EQ(c.site, 0);
  EXPECT_NEAR(c.t, 2.0, 1e-12);  // centre distance (1 + 1)/2 = 1 reached at z = -4
  EXPECT_NEAR(ref.state().v[0][2], 0.8, 1e-12);
  EXPECT_NEAR(ref.state().v[0][0], 0.5, 1e-12);
}

/// Random non-overlapping positions with |z| < zmax.
core::ParticleState gas_between_walls(std::size_t n, const Vec3& L, double zmax, unsigned seed) {
  core::ParticleState s = box_state(L);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> g(0.0, 1.0);
  while (s.size() < n) {
    const Vec3 x(u(rng) * L[0], u(rng) * L[1], 2.0 * zmax * u(rng));
    bool ok = true;
    for (const Vec3& y : s.x) {
      Vec3 d = x - y;
      d[0] -= L[0] * std::round(d[0] / L[0]);
      d[1] -= L[1] * std::round(d[1] / L[1]);
      ok = ok && d.norm() > 1.05;
    }
    if (ok) add_particle(s, x, Vec3(g(rng), g(rng), g(rng)));
  }
  return s;
}

/// Checks that no particle overlaps another or a wall particle, or passes a backstop.
void expect_inside_and_apart(const core::ParticleState& s, const ReferenceBounds& b) {
  const Vec3& L = s.box.length;
  auto xy = [&](Vec3 d) {
    d[0] -= L[0] * std::round(d[0] / L[0]);
    d[1] -= L[1] * std::round(d[1] / L[1]);
    return d;
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j)
      ASSERT_GT(xy(s.x[j] - s.x[i]).norm(), 1.0 - 1e-9) << i << " " << j;
    for (const core::Wall& w : b.walls) {
      ASSERT_GT(w.side * (w.backstop_contact_z() - s.x[i][2]), -1e-9) << i;
      const Vec3 shift(w.velocity_x * s.time, 0.0, 0.0);
      for (const Vec3& site : w.sites)
        ASSERT_GT(xy(s.x[i] - site - shift).norm(), 0.5 * (1.0 + w.diameter) - 1e-9) << i;
    }
  }
}

ReferenceBounds rough_walls(const Vec3& L, double v_top, double v_bottom, const Vec3& g) {
  core::WallSpec spec;
  spec.jitter_xy = 0.2;
  spec.jitter_z = 0.2;
  spec.seed = 3;
  ReferenceBounds b;
  b.walls.push_back(core::make_wall(spec, L[0], L[1], L[2], -1, v_bottom));
  b.walls.push_back(core::make_wall(spec, L[0], L[1], L[2], +1, v_top));
  b.gravity = g;
  return b;
}

TEST(ReferenceWalls, ElasticGasBetweenRoughWallsConservesEnergyUnderGravity) {
  const Vec3 L(8.0, 8.0, 8.0);
  const ReferenceBounds b = rough_walls(L, 0.0, 0.0, Vec3(0.0, 0.0, -0.5));
  const core::ParticleState s0 = gas_between_walls(40, L, 2.5, 11);
  auto energy = [&](const core::ParticleState& s) {
    double e = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
      e += 0.5 * s.v[i].squaredNorm() - b.gravity.dot(s.x[i]);
    return e;
  };
  ReferenceEngine ref(s0, b, 1.0);
  const double e0 = energy(s0);
  int pairs = 0, sites = 0;
  for (int k = 0; k < 3000; ++k) {
    const ReferenceCollision c = ref.step();
    (c.j >= 0 ? pairs : sites) += 1;
    if (k % 100 == 0) expect_inside_and_apart(ref.state(), b);
  }
  expect_inside_and_apart(ref.state(), b);
  EXPECT_NEAR(energy(ref.state()), e0, 1e-9 * std::abs(e0));
  EXPECT_GT(pairs, 100);
  EXPECT_GT(sites, 100);
}

TEST(ReferenceWalls, MovingRoughWallsShearAndHeatAnElasticGas) {
  const Vec3 L(8.0, 8.0, 8.0);
  const ReferenceBounds b = rough_walls(L, 1.0, -1.0, Vec3::Zero());
  core::ParticleState s0 = gas_between_walls(40, L, 2.5, 12);
  for (auto& v : s0.v) v *= 0.1;  // cold start: the walls do work on the gas
  ReferenceEngine ref(s0, b, 1.0);
  auto kinetic = [](const core::ParticleState& s) {
    double e = 0.0;
    for (const auto& v : s.v) e += 0.5 * v.squaredNorm();
    return e;
  };
  auto momentum_x = [](const core::ParticleState& s) {
    double p = 0.0;
    for (const auto& v : s.v) p += v[0];
    return p;
  };
  // Pair collisions conserve momentum, so the change of the total x momentum at a wall event is
  // the impulse that wall gave: the top wall (+x) drags the gas along +x, the bottom one along -x.
  double impulse[2] = {0.0, 0.0};
  for (int k = 0; k < 3000; ++k) {
    const double before = momentum_x(ref.state());
    const ReferenceCollision c = ref.step();
    const double change = momentum_x(ref.state()) - before;
    if (c.j >= 0) {
      ASSERT_NEAR(change, 0.0, 1e-12);
    } else {
      impulse[c.wall] += change;
    }
  }
  expect_inside_and_apart(ref.state(), b);
  EXPECT_GT(kinetic(ref.state()), 10.0 * kinetic(s0));
  EXPECT_LT(impulse[0], 0.0);  // bottom wall, moving at -1
  EXPECT_GT(impulse[1], 0.0);  // top wall, moving at +1
}

}  // namespace
}  // namespace granular::edmd
