// Tier T0 (unit): light/dark mixing profile, slowest-mode amplitude and its decay fit.
#include "sim/core/observables/mixing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sim/core/constants.hpp"

namespace granular::core::observables {
namespace {

TEST(Mixing, StepProfileProjectsToTwoOverPi) {
  // Phi* = 1 above z = 0 and 0 below: A1 = 2/pi exactly (THEORY.md 1.8) when z = 0 is a layer
  // boundary, for both geometries; the fully mixed profile gives 0.
  for (MixingGeometry g : {MixingGeometry::kPeriodic, MixingGeometry::kNoFluxWalls}) {
    for (std::size_t layers : {2u, 10u, 64u}) {
      const LayerGrid grid{-5.0, 5.0, layers, g == MixingGeometry::kPeriodic};
      std::vector<double> f(layers, 0.0);
      for (std::size_t l = layers / 2; l < layers; ++l) f[l] = 1.0;
      EXPECT_NEAR(slowest_mode_amplitude(f, grid, g), 2.0 / kPi, 1e-14);  // rounding
      std::vector<double> mixed(layers, 0.5);
      EXPECT_NEAR(slowest_mode_amplitude(mixed, grid, g), 0.0, 1e-15);
    }
  }
}

TEST(Mixing, SpeciesFractionCountsCentres) {
  const LayerGrid grid{-2.0, 2.0, 2, true};
  const std::vector<Vec3> x = {Vec3(0, 0, -1.5), Vec3(0, 0, -0.5), Vec3(0, 0, 0.5), Vec3(0, 0, 1.9),
                               Vec3(0, 0, 2.5)};  // last folds to -1.5
  const std::vector<std::uint8_t> s = {0, 1, 0, 0, 1};
  const std::vector<double> f = species_fraction(grid, x, s, 0);
  EXPECT_DOUBLE_EQ(f[0], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(f[1], 1.0);
}

TEST(Mixing, RandomWalkersDecayAtTheFickianRate) {
  // Independent walkers in a periodic z box of height Lz with Gaussian steps: the mean colour
  // profile obeys the diffusion equation exactly, so A1(t) ~ exp(-4 pi^2 D t / Lz^2) after the
  // fast modes (n = 19, 21 for 20 layers) have died out.
  constexpr std::size_t kN = 20000;
  const double lz = 20.0;
  const double d = 0.05;
  const double h = 5.0;
  Box box;
  box.length = Vec3(10.0, 10.0, lz);
  std::mt19937_64 rng(4242);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-0.5 * lz, 0.5 * lz);
  ParticleState s;
  s.box = box;
  s.x.resize(kN, Vec3::Zero());
  s.species.resize(kN);
  for (std::size_t i = 0; i < kN; ++i) {
    s.x[i][2] = u(rng);
    s.species[i] = s.x[i][2] > 0.0 ? 0 : 1;
  }
  MixingOptions opt;
  opt.grid = LayerGrid::from_box(box, 20);
  MixingObserver mix(opt);
  for (int k = 0; k <= 120; ++k) {
    s.time = k * h;
    mix.add(s);
    for (Vec3& p : s.x) {
      p[2] += std::sqrt(2.0 * d * h) * g(rng);
      p[2] -= lz * std::floor(p[2] / lz + 0.5);
    }
  }
  const MixingSeries& ms = mix.series();
  ASSERT_EQ(ms.t.size(), 121u);
  // At t = 0 every layer is pure (colour by sign of z, z = 0 a layer boundary): exactly 2/pi.
  EXPECT_NEAR(ms.a1.front(), 2.0 / kPi, 1e-14);
  // Noise of A1 for random colours: 1/sqrt(2N) = 0.005 (window floor 3x that).
  const MixingDecayFit f = fit_mixing_decay_auto(ms.t, ms.a1, lz, 1.0, MixingGeometry::kPeriodic,
                                                 1.0 / std::sqrt(2.0 * kN));
  // Calibration over seeds 1..40 of this set-up: relative s.d. of the fitted D was 2.3% (the
  // weighted-fit error is ~6x smaller: A1 noise is correlated in time); allow 4 s.d.
  EXPECT_NEAR(f.diffusion, d, 4.0 * 0.023 * d);
  EXPECT_GT(f.t_hi, 300.0);  // the window reaches well into the decay (A1 ~ 0.15 at t = 300)
}

TEST(Mixing, WallGeometryUsesHalfWavenumber) {
  // Synthetic A1(t) = 0.6 exp(-lambda t): D = lambda / (pi^2 sigma*^2) for walls and a quarter
  // of that for periodic boxes (exact up to rounding).
  const double lz = 12.0;
  const double lambda = 0.01;
  std::vector<double> t;
  std::vector<double> a;
  for (int k = 0; k < 50; ++k) {
    t.push_back(2.0 * k);
    a.push_back(0.6 * std::exp(-lambda * t.back()));
  }
  const auto fw = fit_mixing_decay(t, a, lz, 1.0, MixingGeometry::kNoFluxWalls, 0.0, 1e9);
  const auto fp = fit_mixing_decay(t, a, lz, 1.0, MixingGeometry::kPeriodic, 0.0, 1e9);
  EXPECT_NEAR(fw.rate, lambda, 1e-12);
  EXPECT_NEAR(fw.diffusion, lambda * lz * lz / (kPi * kPi), 1e-10);
  EXPECT_NEAR(fp.diffusion, 0.25 * fw.diffusion, 1e-10);
}

}  // namespace
}  // namespace granular::core::observables
