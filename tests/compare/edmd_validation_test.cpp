/// Tier: validation (quick subset, runs by default). The event-driven engine against closed-form
/// kinetic theory, with fixed seeds:
///  - elastic hard spheres in equilibrium: collision frequency (Enskog, Carnahan-Starling g0) and
///    pressure (Carnahan-Starling equation of state) at phi = 0.1 ... 0.4 (issue: 2 % and 1 %);
///  - homogeneous cooling at phi = 0.1, e = 0.9 against Haff's law with the Enskog cooling rate
///    (issue: 3 %).
/// The reference formulas are written out here on purpose (independent of theory/):
///   g0 = (1 - phi/2)/(1 - phi)^3 (Carnahan & Starling 1969)
///   omega_E = 4 sqrt(pi) n sigma^2 g0 sqrt(theta)            (collisions per particle per time)
///   Z = p/(n theta) = 1 + 4 phi g0
///   zeta = (4/3) sqrt(pi) (1 - e^2) n sigma^2 g0 sqrt(theta) (1 + 3 a2/16),
///   a2 = 16 (1-e)(1-2e^2)/(81 - 17e + 30 e^2 (1-e))         (van Noije & Ernst 1998)
///   theta(t) = theta0/(1 + t/t0)^2, t0 = 2/zeta(theta0)     (Haff 1983)
#include <gtest/gtest.h>

#include <cmath>
#include <vector>
#include <cstdio>

#include "sim/core/constants.hpp"
#include "sim/edmd/engine.hpp"
#include "tests/support/scene_builders.hpp"

namespace granular {
namespace {

using core::kPi;
using core::Vec3;

class VirialRecorder : public core::Observer {
 public:
  void on_collision(const core::CollisionRecord& c) override {
    virial += c.r_ij.dot(c.impulse);
    ++collisions;
  }
  double virial = 0.0;
  std::int64_t collisions = 0;
};

double temperature(const core::ParticleState& s) {
  Vec3 mean = Vec3::Zero();
  for (const auto& v : s.v) mean += v;
  mean /= static_cast<double>(s.size());
  double k = 0.0;
  for (const auto& v : s.v) k += (v - mean).squaredNorm();
  return k / (3.0 * static_cast<double>(s.size()));
}

double g0_cs(double phi) { return (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3); }

class ElasticEquilibrium : public ::testing::TestWithParam<double> {};

TEST_P(ElasticEquilibrium, CollisionFrequencyAndPressureMatchEnskogCarnahanStarling) {
  const double phi = GetParam();
  const std::int64_t n = 1000;
  core::Scene scene = test::periodic_gas(n, phi, 1.0, 1234);
  scene.initial.melt_collisions_per_particle = 50.0;  // equilibrate the lattice away
  auto engine = edmd::make_engine(scene);
  VirialRecorder rec;
  // Discard 50 more collisions per particle, then measure over 600 per particle.
  double t = 0.0;
  while (engine->counters().collisions < 25 * n) engine->advance_to(t += 0.1);
  engine->add_observer(&rec);
  const double t_start = engine->time();
  const double theta = temperature(engine->state());  // conserved: elastic, zero momentum
  while (rec.collisions < 300 * n) engine->advance_to(t += 0.1);
  const double duration = engine->time() - t_start;
  const double number_density = 6.0 * phi / kPi;
  const double rate = 2.0 * static_cast<double>(rec.collisions) / (static_cast<double>(n) * duration);
  const double rate_enskog = 4.0 * std::sqrt(kPi) * number_density * g0_cs(phi) * std::sqrt(theta);
  // p V = N theta + (1/(3 dt)) sum r_ij . J_j  (m = sigma = 1)
  const double z = 1.0 + rec.virial / (3.0 * duration * static_cast<double>(n) * theta);
  const double z_cs = 1.0 + 4.0 * phi * g0_cs(phi);
  // Tolerances (issue): 2 % on the rate, 1 % on Z. Statistics: 3e5 collisions give a relative
  // standard error of the rate of ~0.2 % and of Z - 1 of ~0.3 %; CS itself is within ~0.3 % of
  // simulation below freezing, and finite-N corrections at N = 1000 are O(1/N).
  EXPECT_NEAR(rate / rate_enskog, 1.0, 0.02) << "phi = " << phi;
  EXPECT_NEAR(z / z_cs, 1.0, 0.01) << "phi = " << phi << " Z = " << z << " Z_CS = " << z_cs;
  RecordProperty("rate_ratio", std::to_string(rate / rate_enskog));
  RecordProperty("Z_ratio", std::to_string(z / z_cs));
}

INSTANTIATE_TEST_SUITE_P(PhiSweep, ElasticEquilibrium, ::testing::Values(0.1, 0.2, 0.3, 0.4));

TEST(HomogeneousCooling, FollowsHaffsLawWithEnskogCoolingRate) {
  const double phi = 0.1, e = 0.9;
  const std::int64_t n = 2000;
  const double a2 = 16.0 * (1 - e) * (1 - 2 * e * e) / (81 - 17 * e + 30 * e * e * (1 - e));
  // The instantaneous temperature of N = 2000 particles fluctuates by ~1.5 % (one seed), so the
  // test averages theta / theta_Haff over 8 independent seeds: ~0.5 % standard error, and the
  // issue's 3 % tolerance is then a > 5 sigma test of the cooling law itself.
  const std::vector<double> fracs = {0.25, 0.5, 1.0, 1.5};
  std::vector<double> mean(fracs.size(), 0.0);
  double worst_seed = 0.0;
  const std::vector<std::uint64_t> seeds = {21, 22, 23, 24, 25, 26, 27, 28};
  for (const std::uint64_t seed : seeds) {
    core::Scene scene = test::periodic_gas(n, phi, e, seed);
    scene.initial.melt_collisions_per_particle = 20.0;
    auto engine = edmd::make_engine(scene);
    const double theta0 = temperature(engine->state());
    const double zeta0 = (4.0 / 3.0) * std::sqrt(kPi) * (1 - e * e) * (6.0 * phi / kPi) *
                         g0_cs(phi) * std::sqrt(theta0) * (1.0 + 3.0 * a2 / 16.0);
    const double t0 = 2.0 / zeta0;
    for (std::size_t k = 0; k < fracs.size(); ++k) {
      engine->advance_to(fracs[k] * t0);
      const double haff = theta0 / std::pow(1.0 + fracs[k], 2);
      const double ratio = temperature(engine->state()) / haff;
      mean[k] += ratio / static_cast<double>(seeds.size());
      worst_seed = std::max(worst_seed, std::abs(ratio - 1.0));
    }
  }
  double worst = 0.0;
  for (std::size_t k = 0; k < fracs.size(); ++k) {
    // Issue tolerance 3 %: the initial Maxwellian relaxes to the HCS (a2 = -0.015) within a few
    // collisions, which shifts theta by well under 1 %.
    EXPECT_NEAR(mean[k], 1.0, 0.03) << "t/t0 = " << fracs[k];
    worst = std::max(worst, std::abs(mean[k] - 1.0));
    std::printf("Haff: t/t0 = %.2f  <theta/theta_Haff> over %zu seeds = %.4f\n", fracs[k],
                seeds.size(), mean[k]);
  }
  RecordProperty("haff_worst_relative_deviation", std::to_string(worst));
  RecordProperty("haff_worst_single_seed_deviation", std::to_string(worst_seed));
}

}  // namespace
}  // namespace granular
