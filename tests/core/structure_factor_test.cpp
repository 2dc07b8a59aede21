// Tier T0 (unit): S(k_z) and F(k_z, t) on configurations with known answers (fixed seeds).
#include "sim/core/observables/structure_factor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sim/core/constants.hpp"

namespace granular::core::observables {
namespace {

ParticleState state_of(std::vector<Vec3> x, double t, double lz) {
  ParticleState s;
  s.time = t;
  s.box.length = Vec3(10.0, 10.0, lz);
  s.x = std::move(x);
  return s;
}

TEST(StructureFactor, PerfectLayersGiveBraggPeaksOfHeightN) {
  // 10 equally populated layers of spacing d = 1 in L_z = 10: sum_j e^{i k z_j} vanishes unless
  // m is a multiple of 10, where every phase is 1, so S = N there and 0 elsewhere.
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Vec3> x;
  for (int l = 0; l < 10; ++l)
    for (int k = 0; k < 100; ++k) x.emplace_back(u(rng), u(rng), -5.0 + 0.3 + l);
  const std::vector<double> s = structure_factor_z(x, 10.0, 25);
  const double n = static_cast<double>(x.size());
  for (std::size_t m = 1; m <= 25; ++m) {
    // Phases by repeated multiplication: rounding ~ m * 1e-16 per particle, so relative 1e-9
    // of N is a wide margin.
    const double expected = m % 10 == 0 ? n : 0.0;
    EXPECT_NEAR(s[m - 1], expected, 1e-9 * n) << "m = " << m;
  }
  // The first peak sits at k sigma = 2 pi / d.
  StructureFactorObserver obs(StructureFactorOptions{25, 0, 20, false, 1e-6});
  obs.add(state_of(x, 0.0, 10.0));
  const StructureFactorResult r = obs.result();
  EXPECT_NEAR(r.k[9], 2.0 * kPi, 1e-12);
  EXPECT_NEAR(r.s[9].mean, n, 1e-9 * n);
}

TEST(StructureFactor, IdealGasGivesOne) {
  // Independent uniform z: E|sum e^{ikz}|^2 = N exactly for k = 2 pi m / L_z, m != 0, and
  // S(k) is exponentially distributed (s.d. 1) for large N.
  std::mt19937_64 rng(2);
  const double lz = 13.0;
  std::uniform_real_distribution<double> u(-0.5 * lz, 0.5 * lz);
  constexpr int kSamples = 400;
  StructureFactorOptions opt;
  opt.m_max = 32;
  opt.production_only = false;
  StructureFactorObserver obs(opt);
  for (int k = 0; k < kSamples; ++k) {
    std::vector<Vec3> x(1000);
    for (Vec3& p : x) p = Vec3(0.0, 0.0, u(rng));
    obs.add(state_of(std::move(x), k, lz));
  }
  const StructureFactorResult r = obs.result();
  const double se = 1.0 / std::sqrt(kSamples);  // s.d. 1 over 400 independent samples
  double grand = 0.0;
  for (const Estimate& e : r.s) {
    EXPECT_NEAR(e.mean, 1.0, 4.0 * se);
    // Block error of independent samples ~ se; with >= 20 blocks its relative s.d. is <= 16%
    // (plus the non-Gaussian exponential tail), so accept a factor 2 either way.
    EXPECT_GT(e.error, 0.5 * se);
    EXPECT_LT(e.error, 2.0 * se);
    grand += e.mean;
  }
  // The mean over 32 modes: 12800 independent values, standard error 1/sqrt(12800) = 0.009.
  EXPECT_NEAR(grand / 32.0, 1.0, 4.0 / std::sqrt(32.0 * kSamples));
}

TEST(StructureFactor, IntermediateScatteringOfRandomWalkers) {
  // Independent Gaussian walkers: the distinct part vanishes, so F(k, t) = exp(-D k^2 t).
  std::mt19937_64 rng(3);
  const double lz = 20.0;
  const double d = 0.1;
  const double h = 0.5;
  std::uniform_real_distribution<double> u(-0.5 * lz, 0.5 * lz);
  std::normal_distribution<double> g;
  StructureFactorOptions opt;
  opt.m_max = 4;
  opt.max_lag = 40;
  opt.production_only = false;
  StructureFactorObserver obs(opt);
  std::vector<Vec3> x(2000);
  for (Vec3& p : x) p = Vec3(0.0, 0.0, u(rng));
  for (int s = 0; s < 4000; ++s) {
    obs.add(state_of(x, s * h, lz));
    for (Vec3& p : x) p[2] += std::sqrt(2.0 * d * h) * g(rng);
  }
  const StructureFactorResult r = obs.result();
  ASSERT_EQ(r.lag_time.size(), 41u);
  EXPECT_NEAR(r.sample_interval, h, 1e-12);
  for (std::size_t m = 0; m < 4; ++m) {
    for (std::size_t l : {0u, 5u, 20u, 40u}) {
      const double expected = std::exp(-d * r.k[m] * r.k[m] * r.lag_time[l]);
      EXPECT_NEAR(r.f[m][l].mean, expected, 4.0 * r.f[m][l].error) << "m=" << m << " l=" << l;
    }
    // Every sample is an origin (pending ones included), so F(k, 0) averages the same |Q|^2
    // values as S(k): equal up to summation order.
    EXPECT_NEAR(r.f[m][0].mean, r.s[m].mean, 1e-12);
  }
}

TEST(StructureFactor, UnequalSpacingRejectedWhenCorrelating) {
  StructureFactorOptions opt;
  opt.m_max = 2;
  opt.max_lag = 3;
  StructureFactorObserver obs(opt);
  const std::vector<Vec3> x(5, Vec3::Zero());
  obs.add(state_of(x, 0.0, 4.0));
  obs.add(state_of(x, 1.0, 4.0));
  EXPECT_THROW(obs.add(state_of(x, 2.5, 4.0)), std::runtime_error);
}

}  // namespace
}  // namespace granular::core::observables
