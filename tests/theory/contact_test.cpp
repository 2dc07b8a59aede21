// Validation: ARKODE contact integration against the closed forms (SPEC.md §2, THEORY.md §4.4, S9).
#include "theory/contact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "tests/theory/printed_value.hpp"

namespace granular::theory {
namespace {

using test_support::matches_printed;
const double kPi = std::numbers::pi;

// 4.8 mm glass bead (seed Sec. II B): m = rho pi sigma^3/6 with rho = 2500 kg/m^3.
const double kGlassMass = 2500.0 * kPi * std::pow(4.8e-3, 3) / 6.0;
constexpr double kHertzK = 2.24e9;  // Pa m^(1/2), seed value

TEST(Contact, HertzCoefficientAndScaling) {
  EXPECT_TRUE(matches_printed(hertz_contact_time_coefficient(), "3.2181"));
  // Energy conservation of the closed form: (1/2) mu V^2 = (2/5) K delta_max^(5/2).
  const auto h = hertz_impact(kGlassMass, kHertzK, 2.19);
  EXPECT_NEAR(0.4 * kHertzK * std::pow(h.max_overlap, 2.5) / (0.5 * kGlassMass * 2.19 * 2.19), 1.0,
              1e-14);
  // T_c ∝ V^(-1/5): seed Table II ratio (5.50/2.19)^(-0.2) = 0.832.
  EXPECT_TRUE(matches_printed(hertz_impact(kGlassMass, kHertzK, 5.50).contact_time / h.contact_time,
                              "0.832"));
}

TEST(Contact, OdeReproducesHertzClosedForm) {
  // Undamped Hertz through the generic ODE path: contact time, restitution 1, peak force and
  // maximum overlap. ARKODE tolerance 1e-11 (scaled variables) -> agreement ~1e-10; the peak force
  // comes from a parabola through samples 1/2000 of the contact apart (error ~1e-10).
  // Tolerance 1e-8 relative.
  for (double v : {0.1, 2.19, 5.5}) {
    const auto exact = hertz_impact(kGlassMass, kHertzK, v);
    const auto ode = integrate_contact(hertz_law(kHertzK), kGlassMass, v);
    EXPECT_NEAR(ode.contact_time / exact.contact_time, 1.0, 1e-8) << "V = " << v;
    EXPECT_NEAR(ode.restitution, 1.0, 1e-8);
    EXPECT_NEAR(ode.peak_force / exact.peak_force, 1.0, 1e-8);
    EXPECT_NEAR(ode.max_overlap / exact.max_overlap, 1.0, 1e-8);
  }
}

TEST(Contact, SeedLinearSpringDashpotValues) {
  // S9: k_n = 6e4 kg/s^2, gamma_n = 3162 1/s, sigma = 4.8 mm, rho = 2500 -> 1.09e-4 s, 0.841.
  const auto s = linear_spring_dashpot(6e4, 3162.0, sphere_mass(2500.0, 4.8e-3));
  EXPECT_TRUE(matches_printed(s.contact_time * 1e4, "1.09"));
  EXPECT_TRUE(matches_printed(s.restitution, "0.841"));
}

TEST(Contact, OdeReproducesKelvinClosedFormAndPeakForce) {
  // Linear Kelvin F = k delta + c delta_dot, mu = m/2: ODE vs closed form (tolerance 1e-8
  // relative, as above). Peak force against the analytic trajectory
  // delta = (V/w) exp(-g t/2) sin(w t), maximised by golden-section search on the exact F(t).
  const double m = kGlassMass;
  const double mu = 0.5 * m;
  const double k = 6e4;
  const double c = 0.5 * m * 3162.0;
  const double v = 1.3;
  const auto exact = kelvin_closed_form(mu, k, c);
  const auto ode = integrate_contact(linear_kelvin_law(k, c), mu, v);
  EXPECT_NEAR(ode.contact_time / exact.contact_time, 1.0, 1e-8);
  EXPECT_NEAR(ode.restitution / exact.restitution, 1.0, 1e-8);

  const double g = c / mu;
  const double w = std::sqrt(k / mu - 0.25 * g * g);
  const auto force = [&](double t) {
    const double decay = std::exp(-0.5 * g * t);
    const double delta = v / w * decay * std::sin(w * t);
    const double rate = v * decay * (std::cos(w * t) - 0.5 * g / w * std::sin(w * t));
    return k * delta + c * rate;
  };
  double a = 0.0, b = exact.contact_time;
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 200; ++i) {
    const double x1 = b - ratio * (b - a), x2 = a + ratio * (b - a);
    (force(x1) < force(x2) ? a : b) = (force(x1) < force(x2) ? x1 : x2);
  }
  EXPECT_NEAR(ode.peak_force / force(0.5 * (a + b)), 1.0, 1e-8);
}

TEST(Contact, KelvinForceZeroEndsEarlier) {
  // End at F = 0 (no tension): k delta + c delta_dot = 0 at tan(w t) = -g w/(w0^2 - g^2/2), the
  // root in (pi/2, pi)/w. Tolerance 1e-8 relative (ARKODE root location at tolerance 1e-11).
  const double mu = 1e-4, k = 5e4, c = 0.8;
  const double g = c / mu, w0sq = k / mu, w = std::sqrt(w0sq - 0.25 * g * g);
  const double phase = kPi + std::atan(-g * w / (w0sq - 0.5 * g * g));
  ContactOptions options;
  options.end = EndOfContact::force_zero;
  const auto ode = integrate_contact(linear_kelvin_law(k, c), mu, 1.0, options);
  EXPECT_NEAR(ode.contact_time / (phase / w), 1.0, 1e-8);
  const double t = phase / w;
  const double rate = std::exp(-0.5 * g * t) * (std::cos(w * t) - 0.5 * g / w * std::sin(w * t));
  EXPECT_NEAR(ode.restitution / -rate, 1.0, 1e-8);
  EXPECT_GT(ode.restitution, kelvin_closed_form(mu, k, c).restitution);
}

TEST(Contact, DampedHertzEnergyBalanceAndTrends) {
  // Seed's damped Hertz G_n(V) = 1.36 (V/V0)^(3/5) + 0.063 (V/V0)^2.8 kg/s, V0 = 1 m/s, sphere on a
  // wall (mu = m). Energy lost = ∫ G delta_dot^2 dt (trapezoid over the 2000-sample curve:
  // relative error ~1e-6, tolerance 1e-5). Restitution falls with V; the contact stays Hertz-like.
  HertzDampingCoefficient damping;
  damping.reference_speed = 1.0;
  ContactOptions options;
  options.record_curve = true;
  double previous_e = 1.0;
  for (double v : {2.19, 3.67, 5.50}) {
    const auto r = integrate_contact(damped_hertz_law(kHertzK, damping), kGlassMass, v, options);
    const double gn = damping(v);
    double dissipated = 0.0;
    for (std::size_t i = 1; i < r.curve.size(); ++i) {
      const double dt = r.curve[i].time - r.curve[i - 1].time;
      dissipated += 0.5 * dt * gn *
                    (r.curve[i].overlap_rate * r.curve[i].overlap_rate +
                     r.curve[i - 1].overlap_rate * r.curve[i - 1].overlap_rate);
    }
    const double lost = 0.5 * kGlassMass * v * v * (1 - r.restitution * r.restitution);
    EXPECT_NEAR(dissipated / lost, 1.0, 1e-5) << "V = " << v;
    EXPECT_LT(r.restitution, previous_e);
    previous_e = r.restitution;
    const double hertz = hertz_impact(kGlassMass, kHertzK, v).contact_time;
    // Damping lengthens the contact (measured +1.5% at 2.19 m/s, +6.5% at 5.5 m/s): it must
    // stay longer than, and within 10% of, the undamped Hertz time.
    EXPECT_GT(r.contact_time, hertz);
    EXPECT_LT(r.contact_time, 1.1 * hertz);
    EXPECT_EQ(r.curve.size(), 2001u);
  }
}

TEST(Contact, FailuresAreErrors) {
  EXPECT_THROW(kelvin_closed_form(1e-4, 1.0, 1.0), std::invalid_argument);  // over-damped
  // Over-damped ODE: the overlap never returns to zero within the horizon.
  ContactOptions short_horizon;
  short_horizon.max_duration_factor = 50.0;
  EXPECT_THROW(integrate_contact(linear_kelvin_law(1.0, 1.0), 1e-4, 1.0, short_horizon),
               std::runtime_error);
  EXPECT_THROW(integrate_contact(hertz_law(1e9), 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(integrate_contact(hertz_law(1e9), 1e-4, -1.0), std::invalid_argument);
  EXPECT_THROW(integrate_contact(NormalForceLaw{}, 1e-4, 1.0), std::invalid_argument);
  // A law with no elastic part cannot stop the impact.
  EXPECT_THROW(integrate_contact([](double, double rate, double) { return 0.1 * rate; }, 1e-4, 1.0),
               std::invalid_argument);
  EXPECT_THROW(hertz_impact(1e-4, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(hertz_stiffness_identical_spheres(7e10, 0.6, 4.8e-3), std::invalid_argument);
  HertzDampingCoefficient bad;
  bad.reference_speed = 0.0;
  EXPECT_THROW(damped_hertz_law(1e9, bad), std::invalid_argument);
}

TEST(Contact, HertzStiffnessConventions) {
  // K = sigma^(1/2)/(3 gamma_Y) for identical spheres, sqrt(2) times that on a flat.
  const double e = 6.3e10, nu = 0.22, sigma = 4.8e-3;
  const double gamma = (1 - nu * nu) / e;
  EXPECT_NEAR(hertz_stiffness_identical_spheres(e, nu, sigma) / (std::sqrt(sigma) / (3 * gamma)),
              1.0, 1e-14);
  EXPECT_NEAR(
      hertz_stiffness_sphere_flat(e, nu, sigma) / hertz_stiffness_identical_spheres(e, nu, sigma),
      std::sqrt(2.0), 1e-14);
}

}  // namespace
}  // namespace granular::theory
