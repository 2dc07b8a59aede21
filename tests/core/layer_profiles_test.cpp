// Tier T0 (unit): layer profiles of solid fraction, velocity, temperatures and spins.
#include "sim/core/observables/layer_profiles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sim/core/constants.hpp"

namespace granular::core::observables {
namespace {

TEST(LayerProfiles, SphereSlabVolume) {
  const double r = 0.5;
  const double v = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(sphere_slab_volume(0.0, r, -1.0, 1.0), v, 1e-15);
  EXPECT_NEAR(sphere_slab_volume(0.0, r, 0.0, 1.0), 0.5 * v, 1e-15);
  EXPECT_NEAR(sphere_slab_volume(0.3, r, 5.0, 6.0), 0.0, 1e-15);
  // Cap of height h = 0.2: pi h^2 (3R - h) / 3.
  EXPECT_NEAR(sphere_slab_volume(0.0, r, 0.3, 2.0), kPi * 0.04 * (1.5 - 0.2) / 3.0, 1e-15);
  // Additivity over adjacent slabs.
  EXPECT_NEAR(sphere_slab_volume(0.1, r, -0.7, 0.05) + sphere_slab_volume(0.1, r, 0.05, 0.9), v,
              1e-15);
}

ParticleState random_state(std::mt19937_64& rng, std::size_t n, const Box& box, double gamma,
                           const Vec3& sd_v, const Vec3& mean_w, const Vec3& sd_w) {
  ParticleState s;
  s.box = box;
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> g;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x(u(rng) * box.length[0], u(rng) * box.length[1], u(rng) * box.length[2]);
    s.x.push_back(x);
    s.v.emplace_back(gamma * x[2] + sd_v[0] * g(rng), sd_v[1] * g(rng), sd_v[2] * g(rng));
    s.omega.emplace_back(mean_w[0] + sd_w[0] * g(rng), mean_w[1] + sd_w[1] * g(rng),
                         mean_w[2] + sd_w[2] * g(rng));
  }
  return s;
}

TEST(LayerProfiles, SolidFractionAccountsForEveryImage) {
  // Sliced volumes over a grid covering the periodic box sum to N pi/6 exactly, including the
  // spheres that straddle z = +-Lz/2; so the layer mean equals the global phi up to rounding.
  std::mt19937_64 rng(1);
  Box box;
  box.length = Vec3(5.0, 6.0, 7.0);
  const ParticleState s =
      random_state(rng, 200, box, 0.0, Vec3::Ones(), Vec3::Zero(), Vec3::Ones());
  for (std::size_t layers : {1u, 7u, 20u, 33u}) {
    const LayerSnapshot snap =
        layer_snapshot(LayerGrid::from_box(box, layers), s.x, s.v, s.omega, 30.0, 1.0, 0.0);
    double mean = 0.0;
    std::size_t count = 0;
    for (std::size_t l = 0; l < layers; ++l) {
      mean += snap.solid_fraction[l] / static_cast<double>(layers);
      count += snap.count[l];
    }
    EXPECT_NEAR(mean, 200.0 * kPi / 6.0 / 210.0, 1e-12) << layers;
    EXPECT_EQ(count, 200u);
  }
}

TEST(LayerProfiles, TemperaturesMeanVelocityAndSpinsRecovered) {
  // Uniform z, v = (gamma z + c_x, c_y, c_z) with Gaussian c (T = 2.0, 1.0, 0.5), spins
  // Gaussian about (0.1, -0.5, 0.2) with variances (0.8, 0.4, 0.2)^2.
  std::mt19937_64 rng(2);
  Box box;
  box.length = Vec3(8.0, 8.0, 10.0);
  box.shear_rate = 1.0;
  const double gamma = 1.0;
  const Vec3 sd_v(std::sqrt(2.0), 1.0, std::sqrt(0.5));
  const Vec3 mean_w(0.1, -0.5, 0.2);
  const Vec3 sd_w(0.8, 0.4, 0.2);
  const double kappa = 0.4;
  LayerProfileOptions affine;
  affine.grid = LayerGrid::from_box(box, 5);  // width 2: in-layer shear adds gamma^2 4/12
  affine.kappa = kappa;
  affine.affine_shear_rate = gamma;
  affine.production_only = false;
  LayerProfileOptions plain = affine;
  plain.affine_shear_rate = 0.0;
  LayerProfileObserver obs_affine(affine);
  LayerProfileObserver obs_plain(plain);
  for (int k = 0; k < 400; ++k) {
    const ParticleState s = random_state(rng, 500, box, gamma, sd_v, mean_w, sd_w);
    obs_affine.add(s);
    obs_plain.on_sample(Sample{s, 0, 0, false});  // production_only = false: accepted
  }
  const LayerProfile pa = obs_affine.result();
  const LayerProfile pp = obs_plain.result();
  EXPECT_EQ(pa.samples, 400u);
  const double w = 2.0;
  for (std::size_t l = 0; l < 5; ++l) {
    // Each check: within 4 block standard errors of the exact value (samples independent).
    auto near = [](const Estimate& e, double exact) {
      EXPECT_NEAR(e.mean, exact, 4.0 * e.error);
      EXPECT_GT(e.error, 0.0);
    };
    near(pa.count[l], 100.0);
    near(pa.velocity[0][l], gamma * pa.z[l]);  // uniform z in a layer: mean z = centre
    near(pa.velocity[1][l], 0.0);
    near(pa.temperature[0][l], 2.0);
    near(pa.temperature[1][l], 1.0);
    near(pa.temperature[2][l], 0.5);
    near(pa.temperature_mean[l], 3.5 / 3.0);
    // Without the affine subtraction T_x gains the in-layer shear gamma^2 w^2 / 12.
    near(pp.temperature[0][l], 2.0 + gamma * gamma * w * w / 12.0);
    near(pp.temperature[2][l], 0.5);
    for (std::size_t a = 0; a < 3; ++a) {
      near(pa.spin[a][l], mean_w[static_cast<int>(a)]);
      // Theta_a = kappa sigma^2 <(w_a - mean)^2> / 4, sigma = 1.
      near(pa.rotational_temperature[a][l],
           0.25 * kappa * sd_w[static_cast<int>(a)] * sd_w[static_cast<int>(a)]);
    }
    near(pa.rotational_temperature_mean[l], kappa * sd_w.squaredNorm() / 12.0);
    // phi of 500 unit spheres in 640 sigma^3: 0.409 on average per layer.
    near(pa.solid_fraction[l], 500.0 * kPi / 6.0 / 640.0);
  }
}

TEST(LayerProfiles, NoSpinsGiveNaNRotationalEntriesAndProductionFilter) {
  Box box;
  box.length = Vec3(4.0, 4.0, 4.0);
  LayerProfileOptions opt;
  opt.grid = LayerGrid::from_box(box, 2);
  LayerProfileObserver obs(opt);
  ParticleState s;
  s.box = box;
  s.x = {Vec3(0, 0, -1), Vec3(0, 0, -1.5), Vec3(0, 0, 1)};
  s.v = {Vec3(1, 0, 0), Vec3(3, 0, 0), Vec3(0, 0, 0)};
  obs.on_sample(Sample{s, 0, 0, false});  // equilibration: ignored
  EXPECT_EQ(obs.result().samples, 0u);
  obs.on_sample(Sample{s, 0, 0, true});
  const LayerProfile p = obs.result();
  EXPECT_EQ(p.samples, 1u);
  EXPECT_DOUBLE_EQ(p.velocity[0][0].mean, 2.0);
  EXPECT_DOUBLE_EQ(p.temperature[0][0].mean, 2.0);    // ((1-2)^2 + (3-2)^2) / (2 - 1)
  EXPECT_TRUE(std::isnan(p.temperature[0][1].mean));  // one particle: no variance
  EXPECT_TRUE(std::isnan(p.rotational_temperature_mean[0].mean));
  EXPECT_TRUE(std::isnan(p.spin[1][0].mean));
}

}  // namespace
}  // namespace granular::core::observables
