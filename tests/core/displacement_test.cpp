// Tier T0 (unit): MSD with many time origins, diffusion window detection, non-affine
// displacement, self-intermediate scattering, tracer dispersion. Synthetic trajectories with
// known statistics; fixed seeds.
#include "sim/core/observables/displacement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace granular::core::observables {
namespace {

/// A state whose unwrapped() positions are `xu`, stored the way the engines store them: wrapped
/// into the box with image counters and a Lees-Edwards x shift (an arbitrary accumulated value
/// per particle here; only unwrapped() = x + image L + le_shift_x matters to the observers).
ParticleState wrapped_state(const std::vector<Vec3>& xu, double t, const Box& box) {
  ParticleState s;
  s.time = t;
  s.box = box;
  const std::size_t n = xu.size();
  s.x.resize(n);
  s.v.assign(n, Vec3::Zero());
  s.image.resize(n);
  s.le_shift_x.resize(n);
  s.species.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 l = box.length;
    const double iz = std::floor(xu[i][2] / l[2] + 0.5);
    s.le_shift_x[i] = -1.37 * iz;  // what the engine would have accumulated (any value works)
    Vec3 p = xu[i];
    p[2] -= iz * l[2];
    p[0] -= s.le_shift_x[i];
    const double ix = std::floor(p[0] / l[0] + 0.5);
    const double iy = std::floor(p[1] / l[1] + 0.5);
    p[0] -= ix * l[0];
    p[1] -= iy * l[1];
    s.x[i] = p;
    s.image[i] = Int3(static_cast<int>(ix), static_cast<int>(iy), static_cast<int>(iz));
  }
  return s;
}

Box small_box() {
  Box b;
  b.length = Vec3(7.0, 6.0, 8.0);
  b.shear_rate = 0.0;
  return b;
}

TEST(Displacement, UnwrappingHelperRoundTrips) {
  const std::vector<Vec3> xu = {Vec3(30.1, -17.2, 45.3), Vec3(-3.0, 2.0, -9.9)};
  const ParticleState s = wrapped_state(xu, 0.0, small_box());
  for (std::size_t i = 0; i < xu.size(); ++i) {
    EXPECT_LT((s.unwrapped(i) - xu[i]).norm(), 1e-12);
    for (int d = 0; d < 3; ++d) EXPECT_LT(std::abs(s.x[i][d]), 0.5 * small_box().length[d] + 1e-12);
  }
}

TEST(Displacement, RandomWalkRecoversDiffusionCoefficient) {
  // Gaussian steps of variance 2 D h per axis: <dr_a^2> = 2 D t exactly at every lag, so the
  // local slope is 1 throughout and the window should span (nearly) every lag.
  constexpr std::size_t kN = 400;
  constexpr int kSamples = 3000;
  const double h = 0.1;
  const Vec3 d_true(0.05, 0.02, 0.08);
  std::mt19937_64 rng(123);
  std::normal_distribution<double> g;
  MsdOptions opt;
  opt.max_lag = 100;
  opt.origin_stride = 5;
  opt.self_scattering_k = {1.0, 2.0};
  MsdObserver msd(opt);
  std::vector<Vec3> xu(kN, Vec3::Zero());
  for (int s = 0; s < kSamples; ++s) {
    msd.add(wrapped_state(xu, s * h, small_box()));
    for (Vec3& p : xu) {
      for (int a = 0; a < 3; ++a) p[a] += std::sqrt(2.0 * d_true[a] * h) * g(rng);
    }
  }
  const MsdCurve c = msd.curve();
  EXPECT_NEAR(c.sample_interval, h, 1e-12);
  ASSERT_EQ(c.lag_time.size(), 100u);
  for (int a = 0; a < 3; ++a) {
    const DiffusionFit f = msd.fit(static_cast<MsdComponent>(a));
    ASSERT_TRUE(f.found);
    EXPECT_GE(f.points, 90u);  // slope ~ 1 everywhere; the stencil noise may trim a few points
    // 4 block standard errors: a pass band with a false-failure rate ~1e-4 if Gaussian.
    EXPECT_NEAR(f.diffusion, d_true[a], 4.0 * f.block_error) << "axis " << a;
    // and the error itself is small (expected ~1% from ~N * T / t_max independent segments),
    // so the test cannot pass by having huge error bars.
    EXPECT_LT(f.block_error, 0.03 * d_true[a]);
    EXPECT_GT(f.block_error, f.fit_error);  // correlated MSD points: OLS error is optimistic
  }
  // F_s(k, t) = exp(-D k^2 t) exactly for Gaussian steps; compare at the longest lag, where the
  // block error is largest (values ~0.2-0.5; 4 standard errors).
  for (std::size_t k = 0; k < 2; ++k) {
    const double kk = c.k[k];
    for (std::size_t l : {9u, 49u, 99u}) {
      const Estimate e = c.self_scattering[k][l];
      EXPECT_NEAR(e.mean, std::exp(-d_true[2] * kk * kk * c.lag_time[l]), 4.0 * e.error);
    }
  }
}

TEST(Displacement, PersistentWalkWindowSkipsBallisticRegime) {
  // AR(1) velocities v_{n+1} = rho v_n + sqrt(1 - rho^2) v0 xi, x_{n+1} = x_n + v_n dt:
  // MSD(n) = dt^2 v0^2 [n (1+rho)/(1-rho) - 2 rho (1 - rho^n)/(1-rho)^2], ballistic for
  // n << 1/(1-rho), then 2 D t + c with D = dt v0^2 (1+rho) / (2 (1-rho)).
  constexpr std::size_t kN = 400;
  const double dt = 0.05;
  const double v0 = 1.0;
  const double rho = 0.9;
  const int sub = 1;  // one step per sample
  const double d_true = dt * v0 * v0 * (1.0 + rho) / (2.0 * (1.0 - rho));
  std::mt19937_64 rng(77);
  std::normal_distribution<double> g;
  MsdOptions opt;
  opt.max_lag = 300;
  opt.origin_stride = 10;
  MsdObserver msd(opt);
  std::vector<Vec3> xu(kN, Vec3::Zero());
  std::vector<double> v(kN);
  for (double& w : v) w = v0 * g(rng);
  for (int s = 0; s < 6000; ++s) {
    msd.add(wrapped_state(xu, s * dt * sub, small_box()));
    for (std::size_t i = 0; i < kN; ++i) {
      xu[i][2] += v[i] * dt;
      v[i] = rho * v[i] + std::sqrt(1.0 - rho * rho) * v0 * g(rng);
    }
  }
  const MsdCurve c = msd.curve();
  // Exact curve check at a few lags (relative statistical error ~ few %, compare with 4 s.e.).
  for (std::size_t l : {0u, 4u, 29u, 199u}) {
    const double n = static_cast<double>(l + 1);
    const double exact =
        dt * dt * v0 * v0 *
        (n * (1 + rho) / (1 - rho) - 2 * rho * (1 - std::pow(rho, n)) / ((1 - rho) * (1 - rho)));
    EXPECT_NEAR(c.msd[2][l].mean, exact, 4.0 * c.msd[2][l].error) << "lag " << l;
  }
  const DiffusionFit f = msd.fit(MsdComponent::kZ);
  ASSERT_TRUE(f.found);
  // The local slope starts near 2 (ballistic) ...
  EXPECT_GT(f.local_slope[0], 1.8);
  // ... and the window starts where the exact slope 2 D t / (2 D t + c) has dropped to ~1.1:
  // c = -2 dt^2 v0^2 rho / (1-rho)^2 gives t ~ 11 |c| / (2 D) = 5 (lag 100); the measured slope
  // is noisy, so accept t_start in [2.5, 10].
  EXPECT_GT(f.t_start, 2.5);
  EXPECT_LT(f.t_start, 10.0);
  EXPECT_NEAR(f.diffusion, d_true, 4.0 * f.block_error);
  EXPECT_LT(f.block_error, 0.05 * d_true);
}

TEST(Displacement, BallisticMotionHasSlopeTwoAndNoDiffusiveWindow) {
  constexpr std::size_t kN = 50;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  std::vector<Vec3> x0(kN);
  std::vector<Vec3> v(kN);
  for (std::size_t i = 0; i < kN; ++i) {
    x0[i] = Vec3(g(rng), g(rng), g(rng));
    v[i] = Vec3(g(rng), g(rng), g(rng));
  }
  MsdOptions opt;
  opt.max_lag = 50;
  opt.origin_stride = 3;
  MsdObserver msd(opt);
  const double h = 0.25;
  for (int s = 0; s < 200; ++s) {
    std::vector<Vec3> xu(kN);
    for (std::size_t i = 0; i < kN; ++i) xu[i] = x0[i] + v[i] * (s * h);
    msd.add(wrapped_state(xu, s * h, small_box()));
  }
  const MsdCurve c = msd.curve();
  std::vector<double> m(c.msd[1].size());
  for (std::size_t l = 0; l < m.size(); ++l) m[l] = c.msd[1][l].mean;
  // MSD = <v_y^2> t^2 exactly (up to rounding of the unwrapped coordinates, ~1e-13 relative).
  for (double s : local_log_slope(c.lag_time, m)) EXPECT_NEAR(s, 2.0, 1e-9);
  const DiffusionFit f = msd.fit(MsdComponent::kY);
  EXPECT_FALSE(f.found);
}

TEST(Displacement, TaggedSlabAveragesOnlyTheTracersOfEachOrigin) {
  // Movers at |z| < 0.5 run along y at speed 1; the rest sit still at |z| > 2. Tagging the slab
  // [-1, 1) at each origin keeps only the movers: MSD_y = t^2 exactly (all particles: t^2 / 2).
  constexpr std::size_t kN = 40;
  std::vector<Vec3> x0(kN);
  for (std::size_t i = 0; i < kN; ++i)
    x0[i] = Vec3(0.1 * i, 0.0, i % 2 == 0 ? -0.4 + 0.02 * i : (i % 4 == 1 ? 2.5 : -3.0));
  MsdOptions tagged, all;
  tagged.max_lag = all.max_lag = 20;
  tagged.origin_stride = all.origin_stride = 4;
  tagged.tag_z_lo = -1.0;
  tagged.tag_z_hi = 1.0;
  MsdObserver a(tagged), b(all);
  const double h = 0.1;
  for (int s = 0; s < 120; ++s) {
    std::vector<Vec3> xu = x0;
    for (std::size_t i = 0; i < kN; i += 2) xu[i][1] += s * h;
    const ParticleState st = wrapped_state(xu, s * h, small_box());
    a.add(st);
    b.add(st);
  }
  const MsdCurve ca = a.curve(), cb = b.curve();
  for (std::size_t l = 0; l < ca.lag_time.size(); ++l) {
    const double t = ca.lag_time[l];
    EXPECT_NEAR(ca.msd[1][l].mean, t * t, 1e-9 * (1.0 + t * t));
    EXPECT_NEAR(cb.msd[1][l].mean, 0.5 * t * t, 1e-9 * (1.0 + t * t));
    EXPECT_NEAR(ca.msd[2][l].mean, 0.0, 1e-12);
  }
  // A slab nobody is in: no origins at all, not NaN averages.
  tagged.tag_z_lo = 1.0;
  tagged.tag_z_hi = 2.0;
  MsdObserver empty(tagged);
  for (int s = 0; s < 40; ++s) empty.add(wrapped_state(x0, s * h, small_box()));
  EXPECT_EQ(empty.curve().origins[0], 0.0);
}

TEST(Displacement, NonAffineAndTaylorFlowDisplacement) {
  // x_u advances with the affine flow gamma * z_u (z_u piecewise linear between samples, so the
  // trapezoid integral is exact) plus its own random walk D_x; z_u is a random walk D_z.
  // Then dx_na = the x walk alone (2 D_x t) and, with xi the z steps,
  //   <(dx - gamma z0 t)^2> = 2 D_x t + gamma^2 2 D_z (t^3/3 - t h^2/12)   (exact, discrete).
  constexpr std::size_t kN = 400;
  const double h = 0.2;
  const double gamma = 1.0;
  const double dx = 0.03;
  const double dz = 0.05;
  Box box = small_box();
  box.shear_rate = gamma;
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> g;
  MsdOptions opt;
  opt.max_lag = 60;
  opt.origin_stride = 4;
  MsdObserver msd(opt);
  std::vector<Vec3> xu(kN, Vec3::Zero());
  for (Vec3& p : xu) p[2] = 4.0 * g(rng);  // spread in z so that the affine drift is large
  for (int s = 0; s < 3000; ++s) {
    msd.add(wrapped_state(xu, s * h, box));
    for (Vec3& p : xu) {
      const double z_old = p[2];
      p[2] += std::sqrt(2.0 * dz * h) * g(rng);
      p[0] += gamma * h * 0.5 * (z_old + p[2]) + std::sqrt(2.0 * dx * h) * g(rng);
    }
  }
  const DiffusionFit f = msd.fit(MsdComponent::kNonAffineX);
  ASSERT_TRUE(f.found);
  EXPECT_NEAR(f.diffusion, dx, 4.0 * f.block_error);
  EXPECT_LT(f.block_error, 0.05 * dx);
  const MsdCurve c = msd.curve();
  for (std::size_t l : {4u, 19u, 59u}) {
    const double t = c.lag_time[l];
    const double exact = 2 * dx * t + gamma * gamma * 2 * dz * (t * t * t / 3 - t * h * h / 12);
    EXPECT_NEAR(c.taylor_x[l].mean, exact, 4.0 * c.taylor_x[l].error) << "lag " << l;
  }
  // The plain unwrapped <dx^2> is dominated by the affine motion (z spread 4 sigma):
  EXPECT_GT(c.msd[0][59].mean, 10.0 * c.nonaffine_x[59].mean);
}

TEST(Displacement, UnequalSamplingIsRejected) {
  MsdObserver msd(MsdOptions{});
  const std::vector<Vec3> x(3, Vec3::Zero());
  msd.add(wrapped_state(x, 0.0, small_box()));
  msd.add(wrapped_state(x, 0.1, small_box()));
  EXPECT_THROW(msd.add(wrapped_state(x, 0.25, small_box())), std::runtime_error);
}

TEST(Displacement, PartialOriginsThinTheTailAndAreDropped) {
  // Run shorter than max_lag + stride * k: the longest lags have fewer origins.
  MsdOptions opt;
  opt.max_lag = 40;
  opt.origin_stride = 2;
  MsdObserver msd(opt);
  std::vector<Vec3> xu(10, Vec3::Zero());
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g;
  for (int s = 0; s < 50; ++s) {
    msd.add(wrapped_state(xu, s * 1.0, small_box()));
    for (Vec3& p : xu) p[2] += g(rng);
  }
  const MsdCurve c = msd.curve();
  // Origins at samples 0, 2, ..., 48: lag l (1-based) is reached by origins with start <= 49 - l.
  EXPECT_DOUBLE_EQ(c.origins[0], 25.0);
  EXPECT_DOUBLE_EQ(c.origins[39], 5.0);  // starts 0, 2, 4, 6, 8
  const DiffusionFit f = msd.fit(MsdComponent::kZ);
  EXPECT_LE(f.usable, 40u);
  for (std::size_t l = 0; l < f.usable; ++l) EXPECT_GE(c.origins[l], 0.5 * 25.0);
}

TEST(Displacement, TracerSlabDispersion) {
  // Walkers uniform in z; tag |z| < 1: var(t) = 1/3 + 2 D t. A single tagging event with
  // 2000 tracers: the relative error of var(t) - var(0) is ~ sqrt(2/2000) ~ 3%.
  constexpr std::size_t kN = 20000;
  const double d = 0.05;
  const double h = 0.5;
  Box box;
  box.length = Vec3(10.0, 10.0, 20.0);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::vector<Vec3> xu(kN, Vec3::Zero());
  for (Vec3& p : xu) p[2] = u(rng);
  TracerDispersionObserver tracer(TracerOptions{-1.0, 1.0, true});
  for (int s = 0; s < 200; ++s) {
    tracer.add(wrapped_state(xu, 5.0 + s * h, box));
    for (Vec3& p : xu) p[2] += std::sqrt(2.0 * d * h) * g(rng);
  }
  const TracerSeries& ts = tracer.series();
  EXPECT_NEAR(static_cast<double>(ts.tagged), 2000.0, 4.0 * std::sqrt(2000.0));  // binomial
  EXPECT_NEAR(ts.variance_z.front(), 1.0 / 3.0, 0.02);  // uniform on [-1, 1): 1/3 +- ~1.5%
  // Calibration (this set-up, seeds 1..40): the relative s.d. of the fitted D was 3.4% for the
  // explicit window [10, 104.5] and 4.6% for the automatic one (fragmented by the noisy early
  // points, see fit_tracer_dispersion); allow 4 s.d. each.
  const DiffusionFit fe = fit_tracer_dispersion(ts, 10.0, 104.5);
  EXPECT_NEAR(fe.diffusion, d, 4.0 * 0.034 * d);
  const DiffusionFit fa = fit_tracer_dispersion(ts);
  ASSERT_TRUE(fa.found);
  EXPECT_NEAR(fa.diffusion, d, 4.0 * 0.046 * d);
  EXPECT_GE(fa.t_start, 5.0);
}

}  // namespace
}  // namespace granular::core::observables
