/// Tier: hard case (label `hard`; run by the default suite, not by the sanitizer build). A bed
/// at rest on the bottom wall under gravity, the event-driven engine's hardest case: with e < 1
/// a grain bouncing on a wall particle or on grains below it collapses inelastically. The
/// documented regularisation is the TC model (collision.tc): a collision within tc of either
/// partner's previous one is elastic, so no grain collides more often than about once per tc
/// per contact, and the event rate of a bed saturates near N z / (2 tc) (z ~ 6 contacts).
///
/// Checks, for N = 2000 glass-like grains (e = 0.84) dropped from a Maxwellian gas at
/// theta = g sigma onto walls at rest:
///  - the kinetic energy decays by more than two orders of magnitude within 40 time units
///    sqrt(sigma/g) (the free fall from the top takes about 8);
///  - the event rate per unit simulated time in every window stays below N 12 / tc (12 is the
///    kissing number: more would mean collapse beyond the TC bound);
///  - no overlap beyond 1e-9 sigma appears, and every grain stays between the backstops;
///  - the grains end in a bed: 90 % of them in the lower 40 % of the box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim/core/engine.hpp"
#include "sim/edmd/engine.hpp"
#include "tests/support/scene_builders.hpp"

namespace granular {
namespace {

using core::Vec3;

double min_distance(const core::ParticleState& st) {
  // Cell-free O(N^2) check on a small bed: 2e6 pairs.
  double worst = 1e300;
  const Vec3& L = st.box.length;
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::size_t j = i + 1; j < st.size(); ++j) {
      Vec3 d = st.x[j] - st.x[i];
      if (std::abs(d[2]) >= 1.0) continue;
      for (int a = 0; a < 2; ++a) d[a] -= L[a] * std::round(d[a] / L[a]);
      worst = std::min(worst, d.norm());
    }
  return worst;
}

TEST(Settling, DroppedGrainsSettleToABedAtABoundedEventRate) {
  core::Scene s = test::periodic_gas(2000, 0.1, 0.84, 23);
  s.particles.box_aspect = {1.0, 1.0, 2.0};
  core::Walls w;
  w.diameter = w.spacing = 1e-3;
  w.jitter_xy = w.jitter_z = 0.1e-3;
  s.boundary = w;
  s.body_force = core::UniformGravity{Vec3(0.0, 0.0, -9.81)};
  s.initial.temperature = 9.81 * 1e-3;  // theta = g sigma
  const double tu = std::sqrt(1e-3 / 9.81);  // the time unit sqrt(sigma/g)
  const double tc = 0.02;                    // TC window in time units
  s.collapse.tc = tc * tu;
  core::validate(s);
  ASSERT_NEAR(core::reduced_units(s).time, tu, 1e-12);
  auto engine = edmd::make_engine(s);
  const auto n = static_cast<double>(s.particles.count);
  auto kinetic = [&] {
    double e = 0.0;
    for (const auto& v : engine->state().v) e += 0.5 * v.squaredNorm();
    return e / n;
  };
  const double ke0 = kinetic();
  const double lz = engine->state().box.length[2];
  double t = 0.0, worst_rate = 0.0, worst_gap = 1e300;
  std::int64_t events = engine->counters().events;
  for (int k = 0; k < 8; ++k) {
    engine->advance_to(t += 5.0);
    const std::int64_t now = engine->counters().events;
    worst_rate = std::max(worst_rate, static_cast<double>(now - events) / 5.0);
    events = now;
    worst_gap = std::min(worst_gap, min_distance(engine->state()));
    for (const auto& x : engine->state().x) {
      ASSERT_GE(x[2], -0.5 * lz + 0.5 - 1e-9);
      ASSERT_LE(x[2], 0.5 * lz - 0.5 + 1e-9);
    }
  }
  EXPECT_LT(kinetic(), 1e-2 * ke0);
  EXPECT_LT(worst_rate, n * 12.0 / tc);
  EXPECT_GT(worst_gap, 1.0 - 1e-9);
  std::vector<double> z;
  for (const auto& x : engine->state().x) z.push_back(x[2]);
  std::nth_element(z.begin(), z.begin() + 1800, z.end());
  EXPECT_LT(z[1800], -0.5 * lz + 0.4 * lz);
  EXPECT_GT(engine->counters().regularised, 0);
  RecordProperty("worst_event_rate", std::to_string(worst_rate));
  RecordProperty("kinetic_energy_ratio", std::to_string(kinetic() / ke0));
}

// A sheared bed of rough grains under gravity (sigma gamma_dot^2 / g ~ 0.15): before the TC
// window also switched friction off, the rattling grains of the bed drained their energy
// through the tangential restitution, their gaps closed to 1e-11 sigma and the run crawled
// (9e6 events by t* = 4.5, then an inelastic-collapse abort at t* = 4.7).
TEST(Settling, ShearedRoughBedUnderGravityKeepsABoundedEventRate) {
  core::Scene s = test::sheared_gas(500, 0.3, 77);
  s.restitution = core::ImpactVelocityRestitution{0.84, 0.5};
  core::Walls w;
  w.diameter = w.spacing = 1e-3;
  w.jitter_xy = w.jitter_z = 0.1e-3;
  w.top_velocity = 0.02;
  w.bottom_velocity = -0.02;
  s.boundary = w;
  s.body_force = core::UniformGravity{Vec3(0.0, 0.0, -0.1)};
  s.tangential = core::RoughWalton{0.3, 0.2};
  s.collapse.tc = 0.01 * core::reduced_units(s).time;
  core::validate(s);
  auto engine = edmd::make_engine(s);
  const auto n = static_cast<double>(s.particles.count);
  double worst_rate = 0.0;
  std::int64_t events = 0;
  for (int k = 1; k <= 12; ++k) {
    engine->advance_to(0.5 * k);
    const std::int64_t now = engine->counters().events;
    worst_rate = std::max(worst_rate, static_cast<double>(now - events) / 0.5);
    events = now;
  }
  EXPECT_LT(worst_rate, n * 12.0 / 0.01);
  EXPECT_EQ(engine->counters().rapid, 0);
  EXPECT_GT(engine->counters().regularised, 1000);
}

}  // namespace
}  // namespace granular
