// Tier T0 (unit): velocity/spin PDFs and the ln(-ln p_hat) form (fixed seeds).
#include "sim/core/observables/velocity_pdf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace granular::core::observables {
namespace {

TEST(VelocityPdf, HistogramNormalisation) {
  Histogram h(-1.0, 1.0, 4);
  for (double v : {-0.9, -0.1, 0.1, 0.2, 0.99, 1.0, -2.0}) h.add(v);
  EXPECT_EQ(h.underflow(), 1u);
  EXPECT_EQ(h.overflow(), 1u);  // hi is exclusive
  const Pdf p = h.pdf();
  double integral = 0.0;
  for (std::size_t k = 0; k < 4; ++k) integral += p.density[k] * 0.5;
  EXPECT_NEAR(integral, 5.0 / 7.0, 1e-15);  // fraction inside the range
  EXPECT_EQ(p.counts[2], 2u);
  EXPECT_THROW(stretched_form(Histogram(-1.0, 1.0, 4)), std::invalid_argument);  // even bins
}

StretchedFit fit_samples(bool gaussian, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::exponential_distribution<double> e(1.0);
  std::bernoulli_distribution sign(0.5);
  Histogram h(-8.05, 8.05, 161);  // width 0.1, bin centred on 0
  for (int k = 0; k < 1000000; ++k) {
    h.add(gaussian ? g(rng) : (sign(rng) ? 1.0 : -1.0) * e(rng));
  }
  const StretchedForm f = stretched_form(h);
  return fit_stretched_exponent(f, 0.5, 3.0);
}

TEST(VelocityPdf, GaussianHasSlopeTwo) {
  const StretchedFit f = fit_samples(true, 10);
  // Bin averaging biases p_hat by ~ w^2/24 = 4e-4 (w = 0.1 sigma), far below the statistical
  // error; allow 4 standard errors (point errors and the p(0) error combined).
  EXPECT_NEAR(f.exponent, 2.0, 4.0 * f.exponent_error);
  EXPECT_LT(f.exponent_error, 0.05);  // 1e6 samples: a sharp test
  EXPECT_GT(f.p0_error, 0.0);
  // Intercept: -ln(2 sigma^2) = -ln 2 for unit variance.
  EXPECT_NEAR(f.fit.intercept, -std::log(2.0), 4.0 * f.exponent_error);
}

TEST(VelocityPdf, ExponentialHasSlopeOne) {
  const StretchedFit f = fit_samples(false, 11);
  // The Laplace density has a cusp at 0, so the central bin (width w = 0.1) underestimates p(0)
  // by the factor (1 - e^{-w/2})/(w/2) = 0.9754, while the other bins are biased by only
  // sinh(w/2)/(w/2) - 1 = 4e-4. That lowers -ln p_hat by 0.025, which raises the slope fitted
  // over [0.5, 3] by ~ (ln(0.5/0.475) - ln(3/2.975))/ln 6 = 0.024 (seeds 10..13 gave
  // 1.012-1.027 with errors 0.004). Tolerance: that bias bound 0.03 plus 4 standard errors.
  EXPECT_NEAR(f.exponent, 1.0, 0.03 + 4.0 * f.exponent_error);
  EXPECT_LT(f.exponent_error, 0.05);
  // Clearly distinguished from a Gaussian.
  EXPECT_GT(std::abs(f.exponent - 2.0), 10.0 * f.exponent_error);
}

TEST(VelocityPdfObserver, PeculiarVelocityAndSpinRelativeToLayerMeans) {
  // v = (z + c_x, c_y, c_z), c Gaussian with s.d. (1.5, 1, 0.5); spins about (0, -0.5, 0).
  // With the affine subtraction the c_x PDF is the Gaussian of s.d. 1.5 (up to the in-sample
  // layer-mean subtraction, a relative variance change of ~1/n_layer = 1/200).
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Box box;
  box.length = Vec3(10.0, 10.0, 10.0);
  VelocityPdfOptions opt;
  opt.grid = LayerGrid::from_box(box, 10);
  opt.affine_shear_rate = 1.0;
  opt.velocity_range = 8.05;
  opt.spin_range = 4.05;
  opt.bins = 81;
  VelocityPdfObserver obs(opt);
  for (int s = 0; s < 200; ++s) {
    ParticleState st;
    st.box = box;
    for (int i = 0; i < 2000; ++i) {
      const double z = u(rng);
      st.x.emplace_back(u(rng), u(rng), z);
      st.v.emplace_back(z + 1.5 * g(rng), g(rng), 0.5 * g(rng));
      st.omega.emplace_back(0.3 * g(rng), -0.5 + 0.3 * g(rng), 0.3 * g(rng));
    }
    obs.on_sample(Sample{st, 0, 0, true});
  }
  ASSERT_EQ(obs.samples(), 200u);
  // Second moment of each histogram against the imposed variance. 4e5 samples: relative error
  // of a variance sqrt(2/4e5) = 0.22%; bins of width 0.2 add w^2/12 = 0.0033 (Sheppard); the
  // layer-mean subtraction removes 1/200 = 0.5%. Tolerance 2% of the variance covers all.
  const std::array<double, 3> var = {2.25, 1.0, 0.25};
  for (std::size_t a = 0; a < 3; ++a) {
    const Pdf p = obs.velocity()[a].pdf();
    double m2 = 0.0;
    for (std::size_t k = 0; k < p.counts.size(); ++k) {
      m2 += static_cast<double>(p.counts[k]) * p.centres[k] * p.centres[k];
    }
    m2 /= static_cast<double>(p.total);
    EXPECT_NEAR(m2, var[a] + 0.2 * 0.2 / 12.0, 0.02 * var[a]) << "axis " << a;
  }
  // Spin y is centred on its layer mean (-0.5), so its PDF is symmetric about 0 with s.d. 0.3.
  const StretchedFit f = fit_stretched_exponent(stretched_form(obs.spin()[1]), 0.15, 0.9);
  EXPECT_NEAR(f.exponent, 2.0, 4.0 * f.exponent_error);
}

}  // namespace
}  // namespace granular::core::observables
