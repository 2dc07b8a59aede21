// Tier T0 (unit): free-time observer, log-binned histogram and power-law fits, on synthetic
// collision streams with known statistics (fixed seeds).
#include "sim/core/observables/free_times.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace granular::core::observables {
namespace {

CollisionRecord collision(double t, std::int64_t i, std::int64_t j) {
  CollisionRecord c;
  c.t = t;
  c.i = i;
  c.j = j;
  return c;
}

TEST(FreeTimes, LogHistogramEdgesAndCounts) {
  LogHistogram h(1e-3, 1e2, 10);
  ASSERT_EQ(h.counts().size(), 50u);
  EXPECT_NEAR(h.edges().back(), 1e2, 1e-10);
  h.add(1e-3);     // first bin (edges are inclusive below)
  h.add(0.99e-3);  // underflow
  h.add(1e2);      // overflow (top edge exclusive)
  h.add(1.0);      // bin 30 = [1, 10^0.1)
  EXPECT_EQ(h.counts()[0], 1u);
  EXPECT_EQ(h.counts()[30], 1u);
  EXPECT_EQ(h.underflow(), 1u);
  EXPECT_EQ(h.overflow(), 1u);
  EXPECT_EQ(h.total(), 4u);
}

TEST(FreeTimes, PoissonCollisionsGiveExponentialFreeTimes) {
  // Pair collisions at total rate L among N particles, each pair chosen uniformly, plus wall
  // collisions at rate Lw: by thinning, each particle's collisions form a Poisson process of
  // rate lambda = 2 L / N + Lw / N, so free times are exponential with mean 1/lambda.
  constexpr int kN = 100;
  const double rate_pairs = 500.0;
  const double rate_wall = 100.0;
  const double lambda = (2.0 * rate_pairs + rate_wall) / kN;  // = 11
  std::mt19937_64 rng(31337);
  std::exponential_distribution<double> wait(rate_pairs + rate_wall);
  std::uniform_int_distribution<int> pick(0, kN - 1);
  std::bernoulli_distribution is_wall(rate_wall / (rate_pairs + rate_wall));
  FreeTimeOptions opt;
  opt.tau_lo = 1e-5;
  opt.tau_hi = 10.0;
  opt.bins_per_decade = 10;
  FreeTimeObserver obs(opt);
  ParticleState state;  // only its size and time matter to the observer
  state.x.assign(kN, Vec3::Zero());
  double t = 0.0;
  // Collisions before the first production sample are ignored.
  obs.on_collision(collision(-1.0, 0, 1));
  obs.on_sample(Sample{state, 0, 0, false});
  EXPECT_FALSE(obs.active());
  obs.on_sample(Sample{state, 0, 0, true});
  EXPECT_TRUE(obs.active());
  double next_sample = 0.1;
  for (int k = 0; k < 400000; ++k) {
    t += wait(rng);
    while (t > next_sample) {  // samples every 0.1 time units, as an engine would send
      state.time = next_sample;
      obs.on_sample(Sample{state, 0, 0, true});
      next_sample += 0.1;
    }
    const int i = pick(rng);
    if (is_wall(rng)) {
      obs.on_collision(collision(t, i, -1));
    } else {
      int j = pick(rng);
      while (j == i) j = pick(rng);
      obs.on_collision(collision(t, i, j));
    }
  }
  const FreeTimeResult r = obs.result();
  const double n = static_cast<double>(r.intervals);
  EXPECT_GT(n, 7.0e5);
  // Exponential: s.d. = mean, so the standard error of the mean is (1/lambda)/sqrt(n); 4 s.e.
  const double se = 1.0 / (lambda * std::sqrt(n));
  EXPECT_NEAR(r.mean_interval.mean, 1.0 / lambda, 4.0 * se);
  EXPECT_NEAR(r.mean_interval.error, se, 0.01 * se);  // same formula, sample vs true s.d.
  // Rate estimate N T / n_c: relative s.d. 1/sqrt(n_c) (Poisson count), n_c ~ n.
  EXPECT_NEAR(r.mean_free_time.mean, 1.0 / lambda, 4.0 * se);
  // Its block error estimates the same se; with 20-39 time blocks an error estimate has a
  // relative s.d. <= 1/sqrt(2 * 19) = 16%, so allow 4 x 16%.
  EXPECT_NEAR(r.mean_free_time.error, se, 0.65 * se);
  // PDF: bin-averaged exponential density, bins with >= 100 counts, 4 Poisson s.d. each.
  const Pdf p = r.histogram.pdf();
  int checked = 0;
  for (std::size_t k = 0; k < p.counts.size(); ++k) {
    if (p.counts[k] < 100) continue;
    const double a = p.edges[k];
    const double b = p.edges[k + 1];
    const double expected = (std::exp(-lambda * a) - std::exp(-lambda * b)) / (b - a);
    EXPECT_NEAR(p.density[k], expected, 4.0 * p.error[k] + 1e-12) << "bin " << k;
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST(FreeTimes, ParetoTailExponentRecovered) {
  // Free times from a Pareto law, density ~ tau^(-alpha) for tau > tau_m: tau = tau_m
  // U^(-1/(alpha-1)). Fed particle by particle (only each particle's own order matters).
  const double alpha = 3.0;
  const double tau_m = 1e-2;
  std::mt19937_64 rng(2718);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  FreeTimeOptions opt;
  opt.tau_lo = 1e-4;
  opt.tau_hi = 1e4;
  opt.bins_per_decade = 20;
  opt.production_only = false;
  FreeTimeObserver obs(opt);
  for (int i = 0; i < 200; ++i) {
    double t = 0.0;
    obs.on_collision(collision(t, i, -1));
    for (int k = 0; k < 1000; ++k) {
      t += tau_m * std::pow(1.0 - u(rng), -1.0 / (alpha - 1.0));
      obs.on_collision(collision(t, i, -1));
    }
  }
  const FreeTimeResult r = obs.result();
  ASSERT_EQ(r.intervals, 200000u);
  // Range [tau_m, 10 tau_m... 1]: bins fully inside; expected counts there ~ 2e5 (1 - 1e-4).
  const PowerLawFit ml = fit_power_law_max_likelihood(r.histogram, tau_m, 1.0);
  // MLE standard error ~ (alpha - 1)/sqrt(n) = 0.0045 for a pure power law; check the reported
  // one against that within 20% (truncation and binning change it slightly) and the exponent
  // within 4 of them.
  EXPECT_NEAR(ml.exponent_error, (alpha - 1.0) / std::sqrt(static_cast<double>(ml.samples)),
              0.2 * (alpha - 1.0) / std::sqrt(static_cast<double>(ml.samples)));
  EXPECT_NEAR(ml.exponent, alpha, 4.0 * ml.exponent_error);
  EXPECT_NEAR(ml.tau_lo, tau_m, 1e-12);
  const PowerLawFit ls = fit_power_law_least_squares(r.histogram, tau_m, 1.0);
  EXPECT_NEAR(ls.exponent, alpha, 4.0 * ls.exponent_error);
  EXPECT_LT(ls.exponent_error, 0.05);  // not a vacuous pass
}

TEST(FreeTimes, MaxLikelihoodHandlesAlphaNearOne) {
  // Log-uniform samples (alpha = 1 exactly) on [1e-2, 1e2).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  LogHistogram h(1e-3, 1e3, 10);
  for (int k = 0; k < 100000; ++k) h.add(std::pow(10.0, u(rng)));
  const PowerLawFit ml = fit_power_law_max_likelihood(h, 1e-2, 1e2);
  EXPECT_NEAR(ml.exponent, 1.0, 4.0 * ml.exponent_error);
  EXPECT_LT(ml.exponent_error, 0.01);
}

}  // namespace
}  // namespace granular::core::observables
