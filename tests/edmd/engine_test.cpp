/// Tier: unit + hard cases for the event-driven engine. Seeds are fixed in each test.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/edmd/collision_rules.hpp"
#include "sim/edmd/engine.hpp"
#include "sim/edmd/event_queue.hpp"
#include "sim/edmd/reference_engine.hpp"
#include "tests/support/scene_builders.hpp"

namespace granular {
namespace {

using core::Vec3;

/// Records every collision an engine reports.
class Recorder : public core::Observer {
 public:
  void on_collision(const core::CollisionRecord& c) override { log.push_back(c); }
  std::vector<core::CollisionRecord> log;
};

double kinetic_energy(const core::ParticleState& s, double kappa = 0.4) {
  double e = 0.0;
  for (const auto& v : s.v) e += 0.5 * v.squaredNorm();
  for (const auto& w : s.omega) e += 0.125 * kappa * w.squaredNorm();
  return e;
}

Vec3 momentum(const core::ParticleState& s) {
  Vec3 p = Vec3::Zero();
  for (const auto& v : s.v) p += v;
  return p;
}

/// Smallest pair distance (all pairs, Lees-Edwards minimum image), in sigma.
double min_distance(const core::ParticleState& s) {
  const Vec3& L = s.box.length;
  double best = core::kNever;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      Vec3 d = s.x[j] - s.x[i];
      const double k = std::round(d[2] / L[2]);
      d[2] -= k * L[2];
      d[0] -= k * s.box.le_offset;
      d[0] -= L[0] * std::round(d[0] / L[0]);
      d[1] -= L[1] * std::round(d[1] / L[1]);
      best = std::min(best, d.norm());
    }
  }
  return best;
}

TEST(TournamentQueue, MatchesReferenceQueueOnRandomUpdates) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Sizes around the fan-out of 8 and its powers (level boundaries, padded groups).
  for (std::size_t n : {1u, 2u, 3u, 7u, 8u, 9u, 17u, 63u, 64u, 65u, 512u, 513u, 1000u, 4097u}) {
    edmd::TournamentQueue q(n);
    edmd::ReferenceQueue r(n);
    std::uniform_int_distribution<std::size_t> pick(0, n - 1);
    for (int k = 0; k < 20000; ++k) {
      const std::size_t i = pick(rng);
      // Quantised keys produce ties, which both queues must break towards the smaller index.
      const double key = (k % 7 == 0) ? core::kNever : std::floor(u(rng) * 50.0);
      q.update(i, key);
      r.update(i, key);
      ASSERT_EQ(q.top(), r.top()) << "n = " << n << " step " << k;
      ASSERT_EQ(q.top_key(), r.top_key());
    }
  }
}

TEST(CollisionRules, SmoothRuleConservesMomentumAndRestitutes) {
  const Vec3 k = Vec3(1.0, 2.0, -0.5).normalized();
  const Vec3 g(0.7, 0.3, -0.2);
  for (double e : {0.0, 0.5, 0.93, 1.0}) {
    const auto imp = edmd::smooth_collision(k, g, e);
    EXPECT_EQ((imp.dv_i + imp.dv_j).norm(), 0.0);  // exact: dv_j = -dv_i by construction
    const Vec3 g_after = g + imp.dv_i - imp.dv_j;
    // Rounding of a few operations on O(1) numbers.
    EXPECT_NEAR(k.dot(g_after), -e * k.dot(g), 1e-15);
  }
}

TEST(CollisionRules, RoughRuleInvariants) {
  // SPEC §1 / THEORY §4.3: momentum exact; Vn' = -e Vn; Vt' = -beta Vt; energy change formula.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double kappa = 0.4;
  for (int trial = 0; trial < 1000; ++trial) {
    const Vec3 k = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
    Vec3 g(n01(rng), n01(rng), n01(rng));
    if (k.dot(g) < 0) g = -g;
    const Vec3 wi(n01(rng), n01(rng), n01(rng)), wj(n01(rng), n01(rng), n01(rng));
    const double e = 0.84, mu = 0.41, beta0 = (trial % 2) ? 0.0 : 0.4;
    const auto imp = edmd::rough_collision(k, g, wi, wj, e, mu, beta0, kappa, 1.0);
    const Vec3 vc = g - 0.5 * k.cross(wi + wj);
    const double vn = k.dot(vc);
    const Vec3 vt = vc - vn * k;
    const Vec3 g2 = g + imp.dv_i - imp.dv_j;
    const Vec3 vc2 = g2 - 0.5 * k.cross(wi + wj + 2.0 * imp.dw);
    const double vn2 = k.dot(vc2);
    const Vec3 vt2 = vc2 - vn2 * k;
    // All checks are identities up to rounding of O(10) flops on O(1) values: 1e-13.
    EXPECT_EQ((imp.dv_i + imp.dv_j).norm(), 0.0);
    EXPECT_NEAR(vn2, -e * vn, 1e-13);
    EXPECT_NEAR((vt2 + imp.beta * vt).norm(), 0.0, 1e-13);
    // Energy (m = 1, I = kappa/4): Delta E = -(1/4)(1-e^2)vn^2 - (1/4)(kappa/(1+kappa))(1-b^2)vt^2
    const Vec3 vi(0.3, -0.1, 0.2);
    const Vec3 vj = vi - g;
    auto energy = [&](const Vec3& a, const Vec3& b, const Vec3& wa, const Vec3& wb) {
      return 0.5 * (a.squaredNorm() + b.squaredNorm()) +
             0.125 * kappa * (wa.squaredNorm() + wb.squaredNorm());
    };
    const double de = energy(vi + imp.dv_i, vj + imp.dv_j, wi + imp.dw, wj + imp.dw) -
                      energy(vi, vj, wi, wj);
    const double expected = -0.25 * (1 - e * e) * vn * vn -
                            0.25 * (kappa / (1 + kappa)) * (1 - imp.beta * imp.beta) * vt.squaredNorm();
    EXPECT_NEAR(de, expected, 1e-12);
    // Angular momentum about the contact point: (sigma/2)k x dv_i + I dw ... equivalently each
    // particle's angular momentum about the contact point is conserved: I dw_i = (1/2) k x J.
    const Vec3 lhs = 0.25 * kappa * imp.dw;
    const Vec3 rhs = 0.5 * k.cross(-imp.dv_i) * -1.0;
    EXPECT_NEAR((lhs - rhs).norm(), 0.0, 1e-13);
  }
}

TEST(Engine, ElasticEnergyAndMomentumConservedOver1e6Events) {
  core::Scene s = test::periodic_gas(500, 0.3, 1.0, 42);
  auto engine = edmd::make_engine(s);
  const core::ParticleState s0 = engine->state();
  const double e0 = kinetic_energy(s0);
  const Vec3 p0 = momentum(s0);
  double t = 0.0;
  while (engine->counters().events < 1'000'000) engine->advance_to(t += 1.0);
  const core::ParticleState& s1 = engine->state();
  // Each collision conserves energy to ~1 ulp of the pair energy; 1e6 random-sign roundings of
  // relative size 1e-16 on a total of N = 500 particles stay far below 1e-10 (issue bound).
  EXPECT_LT(std::abs(kinetic_energy(s1) - e0) / e0, 1e-10);
  // Momentum: dv_j = -dv_i exactly, so the sum changes only by rounding of the additions.
  EXPECT_LT((momentum(s1) - p0).norm(), 1e-10);
  EXPECT_GT(engine->counters().collisions, 300'000);
}

TEST(Engine, NoOverlapUnderShearWithImpactVelocityRestitution) {
  core::Scene s = test::sheared_gas(400, 0.45, 5);
  s.restitution = core::ImpactVelocityRestitution{0.84, 0.5};
  auto engine = edmd::make_engine(s);
  double worst = core::kNever;
  for (int k = 1; k <= 60; ++k) {
    engine->advance_to(0.25 * k);
    worst = std::min(worst, min_distance(engine->state()));
  }
  // Issue bound: no overlap beyond 1e-9 sigma, ever (sampled 60 times over 15 strain units).
  EXPECT_GT(worst, 1.0 - 1e-9);
  EXPECT_GT(engine->counters().collisions, 10000);
}

TEST(Engine, NoOverlapAcrossTheLeesEdwardsBoundaryOfADiluteShearedGas) {
  // Dilute sheared gas: most pairs that meet across z = +-Lz/2 come from cells far apart in x,
  // and the across-boundary neighbour relation of the two layers is not symmetric, so an x, y
  // or z transit must scan the other layer's cells that the move made neighbours (issue 12,
  // item 6). Without that scan, at these parameters about one sampled state in 20 held an
  // overlap of up to 0.5 sigma; the test samples 100 states over 20 strain units.
  core::Scene s = test::sheared_gas(1372, 0.2, 12);
  auto engine = edmd::make_engine(s);
  double worst = core::kNever;
  for (int k = 1; k <= 100; ++k) {
    engine->advance_to(0.2 * k);
    worst = std::min(worst, min_distance(engine->state()));
  }
  EXPECT_GT(worst, 1.0 - 1e-9);  // the engine's bound: no overlap beyond 1e-9 sigma
  EXPECT_GT(engine->counters().collisions, 20000);
}

/// Runs the engine and the O(N^2) synchronised twin (smooth spheres, constant e) from the same
/// state and compares the first `compared` collisions: same pairs, same times. Delayed-state vs
/// synchronised streaming differ by rounding, amplified by the chaos of hard-sphere dynamics
/// (about one e-fold per collision per particle): 1e-9 relative over at most ~12 collisions per
/// particle is comfortably above that growth. Returns the engine's cell crossings.
std::int64_t expect_matches_twin(const core::Scene& s, double e, int compared) {
  const core::ParticleState init = edmd::initial_state(s);
  edmd::ReferenceEngine ref(init, init.box.shear_rate, e);
  auto engine = edmd::make_engine(s, init);
  Recorder rec;
  engine->add_observer(&rec);
  double t = 0.0;
  while (static_cast<int>(rec.log.size()) < compared) engine->advance_to(t += 0.01);
  for (int k = 0; k < compared; ++k) {
    const auto r = ref.step();
    const auto& c = rec.log[k];
    EXPECT_EQ(std::min(c.i, c.j), r.i) << "collision " << k;
    EXPECT_EQ(std::max(c.i, c.j), r.j) << "collision " << k;
    EXPECT_NEAR(c.t, r.t, 1e-9 * std::max(1.0, r.t)) << "collision " << k;
    if (::testing::Test::HasFailure()) break;  // later collisions diverge anyway
  }
  return engine->counters().cell_crossings;
}

TEST(Engine, MatchesBruteForceTwinEventByEvent) {
  for (bool shear : {false, true}) {
    SCOPED_TRACE(shear ? "Lees-Edwards" : "periodic");
    core::Scene s = shear ? test::sheared_gas(64, 0.25, 3) : test::periodic_gas(64, 0.25, 0.8, 3);
    s.restitution = core::ConstantRestitution{0.8};
    expect_matches_twin(s, 0.8, 400);
  }
}

// A box long in x (47 cells) makes CellRows cut each line of x cells into two rows, so x steps
// across the cut go through remove + insert and prediction runs are split there.
TEST(Engine, LongBoxWithChunkedRowsMatchesBruteForceTwin) {
  for (bool shear : {false, true}) {
    SCOPED_TRACE(shear ? "Lees-Edwards" : "periodic");
    core::Scene s = shear ? test::sheared_gas(200, 0.1, 4) : test::periodic_gas(200, 0.1, 0.8, 4);
    s.particles.box_aspect = {10.0, 1.0, 1.0};
    s.restitution = core::ConstantRestitution{0.8};
    ASSERT_GT(edmd::initial_state(s).box.length[0], 33.0);  // more than one 32-cell row per line
    EXPECT_GT(expect_matches_twin(s, 0.8, 400), 500);
  }
}

// A dilute box (phi = 0.002, 13,000 sigma^3 for 50 particles) has more than 64 cells per
// particle: the engine widens its cells (here to about 1.6 sigma) so that the grid scales with
// N, and must still find every collision of the brute-force twin. Free paths of about 60 sigma
// amplify rounding by that factor per collision, so only the first 20 collisions (0.8 per
// particle) are compared at 1e-9. The twin itself re-predicts within a horizon shorter than
// any image change (ReferenceEngine::step), which the long flights here need.
TEST(Engine, DiluteBoxWithWidenedCellsMatchesBruteForceTwin) {
  for (bool shear : {false, true}) {
    SCOPED_TRACE(shear ? "Lees-Edwards" : "periodic");
    core::Scene s = shear ? test::sheared_gas(50, 0.002, 6) : test::periodic_gas(50, 0.002, 0.9, 6);
    s.initial.placement = core::Placement::kRandom;
    s.restitution = core::ConstantRestitution{0.9};
    const core::ParticleState init = edmd::initial_state(s);
    ASSERT_GT(init.box.length.prod(), 64.0 * 50.0);
    EXPECT_GT(expect_matches_twin(s, 0.9, 20), 20);
  }
  // phi = 1e-6 at N = 200: a 471-sigma box, 1e8 unit cells; the widened grid stays small.
  core::Scene s = test::sheared_gas(200, 1e-6, 7);
  s.initial.placement = core::Placement::kRandom;
  const auto engine = edmd::make_engine(s);
  EXPECT_LT(engine->memory_bytes(), std::size_t{64} << 20);
}

// 10 cells per axis: transits in every direction far from the sliding face, which the
// 4-cell boxes above barely exercise (face-only rescans after x, y and z transits).
TEST(Engine, TenCellBoxMatchesBruteForceTwin) {
  for (bool shear : {false, true}) {
    SCOPED_TRACE(shear ? "Lees-Edwards" : "periodic");
    core::Scene s = shear ? test::sheared_gas(400, 0.2, 5) : test::periodic_gas(400, 0.2, 0.9, 5);
    s.restitution = core::ConstantRestitution{0.9};
    ASSERT_GE(edmd::initial_state(s).box.length[2], 10.0);
    // 1000 collisions are 5 per particle here, inside the 1e-9 argument above.
    EXPECT_GT(expect_matches_twin(s, 0.9, 1000), 1000);
  }
}

TEST(Engine, RoughMatchesBruteForceTwin) {
  core::Scene s = test::periodic_gas(64, 0.25, 0.84, 9);
  s.tangential = core::RoughWalton{0.41, 0.0};
  const core::ParticleState init = edmd::initial_state(s);
  edmd::ReferenceEngine ref(init, 0.0, 0.84, 0.41, 0.0, 0.4);
  auto engine = edmd::make_engine(s, init);
  Recorder rec;
  engine->add_observer(&rec);
  double t = 0.0;
  while (rec.log.size() < 300) engine->advance_to(t += 0.01);
  for (int k = 0; k < 300; ++k) {
    const auto r = ref.step();
    const auto& c = rec.log[k];
    ASSERT_EQ(std::min(c.i, c.j), r.i) << k;
    ASSERT_EQ(std::max(c.i, c.j), r.j) << k;
    ASSERT_NEAR(c.t, r.t, 1e-9 * std::max(1.0, r.t)) << k;  // same reasoning as above
  }
}

core::ParticleState two_particles(const Vec3& x1, const Vec3& v1, const Vec3& x2, const Vec3& v2,
                                  double box, double shear_rate = 0.0) {
  core::ParticleState s;
  s.box.length = Vec3::Constant(box);
  s.box.shear_rate = shear_rate;
  s.x = {x1, x2};
  s.v = {v1, v2};
  s.image.assign(2, core::Int3::Zero());
  s.le_shift_x.assign(2, 0.0);
  s.species.assign(2, 0);
  return s;
}

TEST(Engine, PairStartingInContactApproachingCollidesAtOnceRecedingDoesNot) {
  core::Scene s = test::periodic_gas(2, 0.01, 1.0, 1);
  s.initial.placement = core::Placement::kRandom;
  for (double sign : {1.0, -1.0}) {
    auto st = two_particles(Vec3(-0.5, 0, 0), Vec3(sign, 0, 0), Vec3(0.5, 0, 0), Vec3(-sign, 0, 0), 8.0);
    auto engine = edmd::make_engine(s, st);
    Recorder rec;
    engine->add_observer(&rec);
    engine->advance_to(1e-12);
    if (sign > 0) {
      ASSERT_EQ(rec.log.size(), 1u);
      EXPECT_EQ(rec.log[0].t, 0.0);
      EXPECT_NEAR(engine->state().v[0][0], -1.0, 1e-15);  // elastic head-on: velocities swap
    } else {
      EXPECT_TRUE(rec.log.empty());
    }
  }
}

TEST(Engine, GrazingCollisionIsFoundOrMissedConsistently) {
  core::Scene s = test::periodic_gas(2, 0.01, 1.0, 1);
  for (double b : {1.0 - 1e-12, 1.0 - 1e-9, 1.0 + 1e-9}) {
    // Impact parameter b (sigma): a collision happens iff b < 1.
    auto st = two_particles(Vec3(-2.0, 0, 0), Vec3(1, 0, 0), Vec3(2.0, b, 0), Vec3(-1, 0, 0), 10.0);
    auto engine = edmd::make_engine(s, st);
    Recorder rec;
    engine->add_observer(&rec);
    engine->advance_to(3.0);
    EXPECT_EQ(rec.log.size(), b < 1.0 ? 1u : 0u) << "b = " << b;
    const auto& f = engine->state();
    EXPECT_GE(min_distance(f), 1.0 - 1e-9);
  }
}

TEST(Engine, LeesEdwardsImageCollisionAcrossTheSlidingFace) {
  // Particle 0 near the top face, particle 1 near the bottom face; with gamma_dot = 1 and
  // Lz = 8 the image of particle 1 above the box sits at x1 + d(t), z1 + 8 with d(t) = 8 t, and
  // moves at v1x + 8. With v1x = -7 the image approaches particle 0 at unit speed from x = -3,
  // at a height difference dz = 0.4: contact at t = 3 - sqrt(1 - 0.16).
  core::Scene s = test::sheared_gas(2, 0.01, 1);
  s.restitution = core::ConstantRestitution{1.0};
  const double L = 8.0;
  auto st = two_particles(Vec3(0.0, 0.0, 3.7), Vec3(0, 0, 0), Vec3(-3.0, 0.0, -3.9),
                          Vec3(-L + 1.0, 0, 0), L, 1.0);
  auto engine = edmd::make_engine(s, st);
  Recorder rec;
  engine->add_observer(&rec);
  engine->advance_to(2.5);
  ASSERT_EQ(rec.log.size(), 1u);
  EXPECT_NEAR(rec.log[0].t, 3.0 - std::sqrt(0.84), 1e-12);  // rounding of the root only
  // In the image frame momentum and (e = 1) energy are conserved.
  const auto& f = engine->state();
  const Vec3 v1_image = f.v[1] + Vec3(L, 0, 0);
  EXPECT_NEAR((f.v[0] + v1_image - Vec3(1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(f.v[0].squaredNorm() + v1_image.squaredNorm(), 1.0, 1e-12);
  // Particle 0 was hit from -x and from above (the image is 0.4 higher): it moves to +x, down.
  EXPECT_GT(f.v[0][0], 0.0);
  EXPECT_LT(f.v[0][2], 0.0);
}

TEST(Engine, InelasticCollapseOfThreeParticlesIsDetected) {
  // Classic 1D collapse (McNamara & Young 1992): a particle between two others collapses for
  // e < 7 - 4 sqrt(3) = 0.072, with collision intervals shrinking geometrically. In double
  // precision the relative velocities round to exactly zero after a few dozen collisions; the
  // engine must flag those rapid collisions and not hang.
  core::Scene s = test::periodic_gas(3, 0.01, 0.05, 1);
  core::ParticleState st;
  st.box.length = Vec3::Constant(20.0);
  st.x = {Vec3(-1.6, 0, 0), Vec3(0, 0, 0), Vec3(1.6, 0, 0)};
  st.v = {Vec3(1, 0, 0), Vec3(0.3, 0, 0), Vec3(-1, 0, 0)};
  st.image.assign(3, core::Int3::Zero());
  st.le_shift_x.assign(3, 0.0);
  st.species.assign(3, 0);
  auto engine = edmd::make_engine(s, st);
  engine->advance_to(5.0);
  EXPECT_GT(engine->counters().rapid, 0);
  const auto& f = engine->state();
  // Collapsed: the three move together at the centre-of-mass velocity 0.1 (to rounding).
  for (const auto& v : f.v) EXPECT_NEAR(v[0], 0.1, 1e-12);
  EXPECT_GT(min_distance(f), 1.0 - 1e-9);
}

TEST(Engine, DenseInelasticGasNeverHangs) {
  // Issue hard case: constant e = 0.5 at phi = 0.5. Either the engine runs (no collapse in this
  // small box) or it reports collapse; it must never hang or overlap. The gas cools as T ~ t^-2,
  // so collisions grow only like log t: advance in geometric steps, bounded in number.
  core::Scene s = test::periodic_gas(500, 0.5, 0.5, 17);
  auto engine = edmd::make_engine(s);
  double t = 0.01;
  try {
    for (int k = 1; k <= 400 && engine->counters().collisions < 1000 * 500; ++k)
      engine->advance_to(t *= 1.2);
    EXPECT_GT(min_distance(engine->state()), 1.0 - 1e-9);
  } catch (const core::SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("inelastic collapse"), std::string::npos) << e.what();
  }
}

TEST(Engine, TcModelRegularisesCollapse) {
  core::Scene s = test::periodic_gas(500, 0.5, 0.5, 17);
  s.collapse.tc = 1e-5 * 0.1;  // 1e-5 reduced time units (the unit here is 0.1 s)
  auto engine = edmd::make_engine(s);
  double t = 0.01;
  EXPECT_NO_THROW(for (int k = 1; k <= 400 && engine->counters().collisions < 1000 * 500; ++k)
                      engine->advance_to(t *= 1.2));
  EXPECT_GE(engine->counters().collisions, 1000 * 500);
  EXPECT_GT(engine->counters().regularised, 0);
  EXPECT_GT(min_distance(engine->state()), 1.0 - 1e-9);
}

}  // namespace
}  // namespace granular
