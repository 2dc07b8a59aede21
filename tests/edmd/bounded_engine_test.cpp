/// Tier: unit. The event-driven engine between rough walls, with and without gravity, against
/// the brute-force twin (reference_engine.hpp) event by event; energy bookkeeping of an elastic
/// gas under gravity; an exact restart; and the walls' impulse records.
///
/// Tolerances: as for the unbounded twin tests (engine_test.cpp), collision times agree to
/// 1e-9 relative: the engine's delayed, falling-frame states and the twin's synchronised lab
/// states differ by rounding, which the chaos of hard-sphere dynamics amplifies by about one
/// e-fold per collision per particle; the comparison stops after ~10 collisions per particle.
/// Energies of elastic runs change only by rounding per collision (1e-9 relative over 1e5
/// collisions); overlaps are tested at 1e-9 sigma.
#include <gtest/gtest.h>

#include <array>

#include <cmath>

#include "sim/core/constants.hpp"
#include "sim/core/observables/block_averager.hpp"
#include "sim/core/observables/wall_stress.hpp"
#include "sim/core/walls.hpp"
#include "sim/edmd/engine.hpp"
#include "sim/edmd/reference_engine.hpp"
#include "tests/support/scene_builders.hpp"

namespace granular {
namespace {

using core::Vec3;

class Recorder : public core::Observer {
 public:
  void on_collision(const core::CollisionRecord& c) override { log.push_back(c); }
  std::vector<core::CollisionRecord> log;
};

/// A gas of n smooth spheres (sigma = 1 mm) between walls of wall particles at -+vw (m/s),
/// jittered by 0.2 sigma, under gravity g (m/s^2), Maxwellian at theta = 1e-4 m^2/s^2.
core::Scene bounded_gas(std::int64_t n, double phi, std::uint64_t seed, double vw, const Vec3& g) {
  core::Scene s = test::periodic_gas(n, phi, 0.8, seed);
  core::Walls w;
  w.diameter = 1e-3;
  w.spacing = 1e-3;
  w.jitter_xy = 0.2e-3;
  w.jitter_z = 0.2e-3;
  w.top_velocity = vw;
  w.bottom_velocity = -vw;
  s.boundary = w;
  if (g.norm() > 0.0) {
    s.body_force = core::UniformGravity{g};
    // Gravity with e < 1 needs the TC model; a window of 1e-9 time units never acts in these
    // gases (the brute-force twin has no TC model), tests that need it set their own.
    s.collapse.tc = 1e-9 * core::reduced_units(s).time;
  }
  core::validate(s);
  return s;
}

/// Gravity of the scene in the engine's reduced units.
Vec3 reduced_gravity(const core::Scene& s) {
  const core::UnitSystem u = core::reduced_units(s);
  return s.gravity() * (u.time * u.time / u.length);
}

/// Compares the first `compared` collisions of the engine and the twin: same grains, same
/// partner (grain, wall particle or backstop of the same wall), same times.
/// `wall_shift`: the walls' x displacement at t = 0 (a run from another run's state).
void expect_matches_twin(const core::Scene& s, double e, int compared, int min_planes = 0,
                         std::array<double, 2> wall_shift = {0.0, 0.0}) {
  core::ParticleState init = edmd::initial_state(s);
  init.box.wall_shift_x = wall_shift;
  edmd::ReferenceBounds bounds{core::make_walls(s), reduced_gravity(s)};
  edmd::ReferenceEngine ref(init, bounds, e, 0.2, 0.3, s.particles.kappa);
  auto engine = edmd::make_engine(s, init);
  Recorder rec;
  engine->add_observer(&rec);
  double t = 0.0;
  while (static_cast<int>(rec.log.size()) < compared) engine->advance_to(t += 0.01);
  int walls = 0, planes = 0;
  for (int k = 0; k < compared; ++k) {
    const auto r = ref.step();
    const auto& c = rec.log[static_cast<std::size_t>(k)];
    if (r.j >= 0) {
      EXPECT_EQ(c.wall, -1) << "collision " << k;
      EXPECT_EQ(std::min(c.i, c.j), r.i) << "collision " << k;
      EXPECT_EQ(std::max(c.i, c.j), r.j) << "collision " << k;
    } else {
      ++walls;
      EXPECT_EQ(c.i, r.i) << "collision " << k;
      EXPECT_EQ(c.wall, r.wall) << "collision " << k;
      // The record points to the wall particle (contact distance 1) or to the backstop (1/2).
      const bool plane = r.site < 0;
      planes += plane ? 1 : 0;
      EXPECT_NEAR(c.r_ij.norm(), plane ? 0.5 : 1.0, 1e-9) << "collision " << k;
    }
    EXPECT_NEAR(c.t, r.t, 1e-9 * std::max(1.0, r.t)) << "collision " << k;
    if (::testing::Test::HasFailure()) break;  // later collisions diverge anyway
  }
  EXPECT_GT(walls, compared / 20) << "too few wall collisions to test them";
  EXPECT_GE(planes, min_planes) << "too few backstop collisions to test them";
  ::testing::Test::RecordProperty("wall_collisions", walls);
  ::testing::Test::RecordProperty("backstop_collisions", planes);
}

TEST(BoundedEngine, MatchesBruteForceTwinWithoutGravity) {
  for (double vw : {0.0, 0.02}) {
    SCOPED_TRACE(vw == 0.0 ? "walls at rest" : "moving walls");
    core::Scene s = bounded_gas(100, 0.2, 3, vw, Vec3::Zero());
    if (vw == 0.0) s.initial.velocity = core::VelocityInit::kMaxwell;
    s.restitution = core::ConstantRestitution{0.8};
    expect_matches_twin(s, 0.8, 600);
  }
}

TEST(BoundedEngine, ShiftedWallsMatchBruteForceTwin) {
  // Walls displaced at t = 0 (initial.from): the engine's wall grid and the twin's sites move
  // by the shift. Random placement fills the slab clear of the wall particles at any shift (an
  // FCC melt stage would bring grains next to the unshifted sites).
  core::Scene s = bounded_gas(100, 0.2, 4, 0.02, Vec3(0.0, 0.0, -0.05));
  s.restitution = core::ConstantRestitution{0.8};
  s.initial.placement = core::Placement::kRandom;
  expect_matches_twin(s, 0.8, 600, 0, {0.37, 3.1});
}

TEST(BoundedEngine, SparseWallsWithBackstopHitsMatchBruteForceTwin) {
  // Sites 2 sigma apart leave gaps through which grains reach the backstop plane.
  core::Scene s = bounded_gas(100, 0.2, 9, 0.02, Vec3(0.0, 0.0, -0.05));
  std::get<core::Walls>(s.boundary).spacing = 2e-3;
  std::get<core::Walls>(s.boundary).jitter_xy = 0.5e-3;
  s.restitution = core::ConstantRestitution{0.8};
  expect_matches_twin(s, 0.8, 600, /*min_planes=*/5);
}

TEST(BoundedEngine, MatchesBruteForceTwinUnderGravity) {
  // Along -z, then tilted so that the parabolas bend the x transits and the wall-column
  // (strip) transits too.
  for (const Vec3& g : {Vec3(0.0, 0.0, -0.05), Vec3(0.02, -0.01, -0.05)}) {
    SCOPED_TRACE(g.transpose());
    core::Scene s = bounded_gas(100, 0.2, 5, 0.02, g);
    s.restitution = core::ConstantRestitution{0.8};
    expect_matches_twin(s, 0.8, 600);
  }
}

TEST(BoundedEngine, RoughSpheresMatchBruteForceTwinUnderGravity) {
  core::Scene s = bounded_gas(100, 0.2, 7, 0.02, Vec3(0.0, 0.0, -0.05));
  s.restitution = core::ConstantRestitution{0.9};
  s.tangential = core::RoughWalton{0.2, 0.3};
  expect_matches_twin(s, 0.9, 600);
}

double mechanical_energy(const core::ParticleState& st, const Vec3& g, double kappa) {
  double e = 0.0;
  for (std::size_t i = 0; i < st.size(); ++i) e += 0.5 * st.v[i].squaredNorm() - g.dot(st.x[i]);
  for (const auto& w : st.omega) e += 0.125 * kappa * w.squaredNorm();
  return e;
}

double min_gap(const core::ParticleState& st) {
  double worst = 1e300;
  const Vec3& L = st.box.length;
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::size_t j = i + 1; j < st.size(); ++j) {
      Vec3 d = st.x[j] - st.x[i];
      for (int a = 0; a < 2; ++a) d[a] -= L[a] * std::round(d[a] / L[a]);
      worst = std::min(worst, d.norm());
    }
  return worst;
}

TEST(BoundedEngine, ElasticGasUnderGravityKeepsItsEnergyAndStaysInTheGap) {
  // Walls at rest: elastic smooth collisions exchange no energy with them, so kinetic plus
  // potential energy is constant up to rounding.
  core::Scene s = bounded_gas(300, 0.25, 11, 0.0, Vec3(0.0, 0.0, -0.05));
  s.initial.velocity = core::VelocityInit::kMaxwell;
  s.restitution = core::ConstantRestitution{1.0};
  auto engine = edmd::make_engine(s);
  const Vec3 g = reduced_gravity(s);
  const double e0 = mechanical_energy(engine->state(), g, s.particles.kappa);
  double t = 0.0;
  double worst = 1e300;
  double z_low = 1e300, z_high = -1e300;
  while (engine->counters().collisions + engine->counters().wall_collisions < 100000) {
    engine->advance_to(t += 1.0);
    const auto& st = engine->state();
    worst = std::min(worst, min_gap(st));
    for (const auto& x : st.x) {
      z_low = std::min(z_low, x[2]);
      z_high = std::max(z_high, x[2]);
    }
  }
  const auto& st = engine->state();
  EXPECT_NEAR(mechanical_energy(st, g, s.particles.kappa), e0, 1e-9 * std::abs(e0));
  EXPECT_GT(worst, 1.0 - 1e-9);
  // The backstops hold every centre at least 1/2 from the wall planes.
  EXPECT_GE(z_low, -0.5 * st.box.length[2] + 0.5 - 1e-9);
  EXPECT_LE(z_high, 0.5 * st.box.length[2] - 0.5 + 1e-9);
  EXPECT_GT(engine->counters().wall_collisions, 1000);
}

TEST(BoundedEngine, RestartContinuesBitForBitUnderGravity) {
  core::Scene s = bounded_gas(200, 0.3, 13, 0.02, Vec3(0.0, 0.0, -0.05));
  s.restitution = core::ImpactVelocityRestitution{0.84, 0.5};
  s.tangential = core::RoughWalton{0.2, 0.3};
  auto a = edmd::make_engine(s);
  a->advance_to(3.0);
  const core::ParticleState mid = a->state();
  const core::RestartExtra extra = a->restart_extra();
  auto b = edmd::make_engine(s, mid);
  b->restore(mid, extra);
  a->advance_to(8.0);
  b->advance_to(8.0);
  const auto& sa = a->state();
  const auto& sb = b->state();
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) {
    ASSERT_EQ(sa.x[i], sb.x[i]) << i;
    ASSERT_EQ(sa.v[i], sb.v[i]) << i;
    ASSERT_EQ(sa.omega[i], sb.omega[i]) << i;
  }
  EXPECT_EQ(a->counters().wall_collisions, b->counters().wall_collisions);
  EXPECT_GT(a->counters().wall_collisions, 100);
}

}  // namespace
}  // namespace granular

namespace granular {
namespace {

Vec3 total_momentum(const core::ParticleState& st) {
  Vec3 p = Vec3::Zero();
  for (const auto& v : st.v) p += v;
  return p;
}

double kinetic_energy(const core::ParticleState& st, double kappa) {
  double e = 0.0;
  for (const auto& v : st.v) e += 0.5 * v.squaredNorm();
  for (const auto& w : st.omega) e += 0.125 * kappa * w.squaredNorm();
  return e;
}

/// Sum of a series times the bin (an integral over the window).
double integral(const core::observables::WallStress& ws, const std::string& k) {
  double s = 0.0;
  for (double x : ws.series().at(k)) s += x * ws.bin();
  return s;
}

// Exact bookkeeping, any state (no statistics): over a window of whole bins the grains'
// momentum changes by the impulses of the walls plus the weight, and their energy by the work
// of the walls and gravity minus the dissipation. Rounding only: 1e-9 relative.
TEST(WallStress, ImpulsesAndWorkBalanceTheGrainsMomentumAndEnergyExactly) {
  core::Scene s = bounded_gas(400, 0.3, 17, 0.03, Vec3(0.01, 0.0, -0.05));
  s.restitution = core::ImpactVelocityRestitution{0.84, 0.5};
  s.tangential = core::RoughWalton{0.2, 0.3};
  auto engine = edmd::make_engine(s);
  const Vec3 g = reduced_gravity(s);
  engine->advance_to(2.0);
  const core::ParticleState a = engine->state();
  const core::Vec3 L = a.box.length;
  core::observables::WallStress ws(0.25, L[0] * L[1], 2.0);
  engine->add_observer(&ws);
  const double t1 = 2.0 + 40 * 0.25;
  engine->advance_to(t1);
  ws.close_bins_until(t1);
  const core::ParticleState& b = engine->state();
  ASSERT_EQ(ws.closed_bins(), 40u);
  const double n = static_cast<double>(a.size());
  // Momentum delivered to wall w over the window: side * P * (bin A) * 6/pi per bin.
  const double to_impulse = L[0] * L[1] * 6.0 / core::kPi;
  Vec3 to_walls = Vec3::Zero();
  for (const char* w : {"bottom", "top"}) {
    const double side = std::string(w) == "bottom" ? -1.0 : 1.0;
    to_walls += side * to_impulse *
                Vec3(integral(ws, std::string("P_xz_") + w), integral(ws, std::string("P_yz_") + w),
                     integral(ws, std::string("P_zz_") + w));
  }
  const Vec3 dp = total_momentum(b) - total_momentum(a);
  const Vec3 expected_dp = -to_walls + n * g * (t1 - 2.0);
  EXPECT_LT((dp - expected_dp).norm(), 1e-9 * (to_walls.norm() + n * g.norm() * (t1 - 2.0)));
  double potential = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) potential -= g.dot(b.unwrapped(i) - a.unwrapped(i));
  const double de = kinetic_energy(b, s.particles.kappa) - kinetic_energy(a, s.particles.kappa);
  const double budget = integral(ws, "power_in") - integral(ws, "dissipation");
  EXPECT_NEAR(de + potential, budget, 1e-9 * integral(ws, "dissipation"));
  EXPECT_GT(integral(ws, "dissipation"), 0.0);
  EXPECT_GT(engine->counters().wall_collisions, 1000);
}

/// Block mean and standard error of the difference of two wall-stress series, a - b. The
/// difference is tested as one series: its running sum is a change of the grains' momentum (or
/// energy), which stays bounded, so its blocks carry the right, anticorrelated error; the two
/// series' separate errors would not.
core::observables::Estimate difference(const core::observables::WallStress& ws,
                                       const std::string& a, const std::string& b) {
  std::vector<double> d(ws.series().at(a).size());
  for (std::size_t k = 0; k < d.size(); ++k) d[k] = ws.series().at(a)[k] - ws.series().at(b)[k];
  return core::observables::block_estimate(d, 10);
}

// Statistical balances of a steady state: without gravity both walls carry the same normal and
// the same shear stress (equal and opposite forces), and the walls' power is dissipated; with
// gravity the bottom wall carries the top's load plus the grains' weight. Tolerance: 4 block
// standard errors of the difference (10 blocks of a correlated series: the error estimate is
// itself uncertain by ~25 %, and 4 of them still fail a real imbalance).
TEST(WallStress, SteadyShearBalancesTheTwoWallsAndTheEnergy) {
  for (double grav : {0.0, -0.02}) {
    SCOPED_TRACE(grav == 0.0 ? "no gravity" : "gravity");
    core::Scene s = bounded_gas(600, 0.3, 19, 0.05, Vec3(0.0, 0.0, grav));
    s.restitution = core::ConstantRestitution{0.9};
    // Under gravity the grains at the bottom wall could collapse inelastically: TC model with a
    // window of 0.01 time units (the documented regularisation).
    if (grav != 0.0) s.collapse.tc = 0.01 * core::reduced_units(s).time;
    auto engine = edmd::make_engine(s);
    const Vec3 g = reduced_gravity(s);
    // The steady state: about 20 strain units without gravity; under gravity the denser
    // bottom layers slow the mean flow down over a longer transient (the grains' momentum
    // relaxes by diffusion across the gap), about 60.
    const double t_eq = grav == 0.0 ? 20.0 : 60.0;
    engine->advance_to(t_eq);
    const core::Vec3 L = engine->state().box.length;
    core::observables::WallStress ws(0.5, L[0] * L[1], t_eq);
    engine->add_observer(&ws);
    engine->advance_to(t_eq + 100.0);
    ws.close_bins_until(t_eq + 100.0);
    const double n = static_cast<double>(engine->state().size());
    // The weight in stress units: N |g_z| / A * pi/6.
    const double weight = n * std::abs(g[2]) / (L[0] * L[1]) * core::kPi / 6.0;
    const auto dz = difference(ws, "P_zz_bottom", "P_zz_top");
    EXPECT_NEAR(dz.mean, weight, 4.0 * dz.error);
    const auto dx = difference(ws, "P_xz_bottom", "P_xz_top");
    EXPECT_NEAR(dx.mean, 0.0, 4.0 * dx.error);
    const auto de = difference(ws, "power_in", "dissipation");
    EXPECT_NEAR(de.mean, 0.0, 4.0 * de.error);
    const auto top = core::observables::block_estimate(ws.series().at("P_zz_top"), 10);
    const auto shear = core::observables::block_estimate(ws.series().at("P_xz_top"), 10);
    EXPECT_GT(top.mean, 4.0 * top.error);        // the grains push on the top wall too
    EXPECT_LT(shear.mean, -4.0 * shear.error);  // sheared with u_x growing with z
  }
}

}  // namespace
}  // namespace granular
