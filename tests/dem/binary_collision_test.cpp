// Binary collisions against closed forms (tier T2, label validation). Each tolerance says which
// discretisation error it covers. Glass beads of the paper: sigma 4.8 mm, rho 2500 kg/m^3.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/dem/binary_collision.hpp"
#include "sim/dem/contact/hertz.hpp"
#include "sim/dem/contact/linear_kelvin.hpp"
#include "sim/dem/model_params.hpp"

namespace granular::dem {
namespace {

constexpr double kSigma = 4.8e-3;
constexpr double kRho = 2500.0;
const double kMass = kRho * core::kPi * kSigma * kSigma * kSigma / 6.0;

BinaryCollisionSetup linear_glass(const char* integrator) {
  BinaryCollisionSetup s;
  s.params.normal_model = "linear";
  s.params.integrator = integrator;
  s.params.rtol = 0.0;  // fixed steps
  s.diameter = kSigma;
  s.density = kRho;
  s.normal_speed = 0.56;
  return s;
}

BinaryCollisionSetup hertz_elastic(const char* integrator, double v) {
  BinaryCollisionSetup s;
  s.params.normal_model = "hertz";
  s.params.hertz_gn_a1 = 0.0;
  s.params.hertz_gn_a2 = 0.0;
  s.params.integrator = integrator;
  s.params.rtol = 0.0;
  s.diameter = kSigma;
  s.density = kRho;
  s.normal_speed = v;
  return s;
}

TEST(BinaryCollision, LinearKelvinPaperValues) {
  // Closed form (test-local): t_c = pi (2k/m - g^2/4)^(-1/2), e = exp(-g t_c/2).
  const double tc = core::kPi / std::sqrt(2.0 * 6e4 / kMass - 3162.0 * 3162.0 / 4.0);
  const double e = std::exp(-3162.0 * tc / 2.0);
  for (const char* integ : {"verlet", "dopri5"}) {
    const auto r = simulate_binary_collision(linear_glass(integ));
    ASSERT_TRUE(r.separated) << integ;
    // dt = t_c/100: Verlet phase error (omega dt)^2/24 ~ 4e-5 and the Hermite end interpolation
    // O(dt^4); 1e-3 relative covers both (DP5 is far more accurate).
    EXPECT_NEAR(r.contact_time / tc, 1.0, 1e-3) << integ;
    // Verlet evaluates the dashpot with the half-step velocity (as LAMMPS fix nve does), a
    // first-order error ~ gamma_n dt / 2 = 1.7e-3 in the dissipated fraction: 5e-3 relative on e.
    EXPECT_NEAR(r.restitution / e, 1.0, 5e-3) << integ;
    // Paper / brief figures, 3 significant digits (+ the Verlet error above for e).
    EXPECT_NEAR(r.contact_time, 1.09e-4, 0.005e-4) << integ;
    EXPECT_NEAR(r.restitution, 0.841, 0.0045) << integ;
  }
}

TEST(BinaryCollision, LinearKelvinWall) {
  // Sphere on a fixed plane: reduced mass m, so t_c = pi (k/m - g^2/16)^(-1/2) and
  // e = exp(-g t_c/4) for the dashpot c = m g/2.
  auto s = linear_glass("verlet");
  s.wall = true;
  const double tc = core::kPi / std::sqrt(6e4 / kMass - 3162.0 * 3162.0 / 16.0);
  const auto r = simulate_binary_collision(s);
  ASSERT_TRUE(r.separated);
  EXPECT_NEAR(r.contact_time / tc, 1.0, 1e-3);  // same discretisation budget as above
  // Verlet's half-step dashpot velocity: first order, gamma_n dt/4 ~ 1.5e-3 (see above).
  EXPECT_NEAR(r.restitution / std::exp(-3162.0 * tc / 4.0), 1.0, 5e-3);
}

TEST(BinaryCollision, HertzContactTimeAtTcOver100) {
  // Elastic Hertz: T_c = 3.2181 (mu/K)^(2/5) V^(-1/5), mu = m/2; e = 1. The brief asks for
  // 0.5 % at dt = t_c/100; we hold both integrators to it.
  for (const char* integ : {"verlet", "dopri5"}) {
    for (double v : {0.56, 2.19, 5.5}) {
      const auto r = simulate_binary_collision(hertz_elastic(integ, v));
      const double tc = 3.2181 * std::pow(0.5 * kMass / 2.24e9, 0.4) * std::pow(v, -0.2);
      ASSERT_TRUE(r.separated);
      EXPECT_NEAR(r.contact_time / tc, 1.0, 5e-3) << integ << " v=" << v;
      EXPECT_NEAR(r.restitution, 1.0, 1e-3) << integ;  // elastic: e = 1 to O(dt^2)
      const auto h = contact::hertz_collision(0.5 * kMass, 2.24e9, v);
      EXPECT_NEAR(r.peak_force / h.peak_force, 1.0, 1e-3) << integ;  // sampled peak, refined
    }
  }
}

TEST(BinaryCollision, TableTwoVelocityScaling) {
  // Paper Table II: V_n = 2.19 ... 5.50 m/s; its simulated T_c (0.97, 0.93, 0.88, 0.85, 0.83,
  // 0.81) follow Hertz's V^(-1/5). Ratios T_c(V)/T_c(2.19) must match V^(-1/5) within 1 %
  // (brief) for (a) the elastic law at dt = t_c/100 and (b) the damped law G_n(V) of the 4.8 mm
  // beads. For (b) V0 = 3 m/s: with the default V0 = 0.5 m/s (which gives e = 0.84 at the
  // 0.56 m/s of Fig. 8) G_n overdamps impacts above ~4 m/s, so Table II cannot have used it;
  // V0 >= 2 m/s is needed (README, "Damping reference speed").
  const std::vector<double> v = {2.19, 2.78, 3.67, 4.24, 4.99, 5.50};
  const std::vector<double> paper = {0.97, 0.93, 0.88, 0.85, 0.83, 0.81};
  for (bool damped : {false, true}) {
    std::vector<double> tc;
    for (double vi : v) {
      auto s = hertz_elastic("verlet", vi);
      if (damped) {
        s.params = BinaryCollisionSetup{}.params;
        s.params.normal_model = "hertz";
        s.params.rtol = 0.0;
        s.params.hertz_gn_v0 = 3.0;
      }
      const auto r = simulate_binary_collision(s);
      ASSERT_TRUE(r.separated);
      tc.push_back(r.contact_time);
    }
    for (std::size_t k = 1; k < v.size(); ++k) {
      const double ratio = tc[k] / tc[0];
      EXPECT_NEAR(ratio / std::pow(v[k] / v[0], -0.2), 1.0, 0.01) << "V=" << v[k] << damped;
      // The paper's printed values have 2 digits (+-0.005 of ~0.9, ~0.6 %): 1 % + 0.6 %.
      EXPECT_NEAR(ratio / (paper[k] / paper[0]), 1.0, 0.016) << "V=" << v[k] << damped;
    }
  }
}

TEST(BinaryCollision, DefaultDampingGivesFigureEightRestitution) {
  // Fig. 8: impact at 0.56 m/s "with e = 0.84". The default G_n(V) (V0 = 0.5 m/s) gives
  // e = 0.839 there; +-0.01 allows for the assumed V0 (not legible in the paper).
  BinaryCollisionSetup s;
  s.params.normal_model = "hertz";
  s.params.integrator = "dopri5";
  s.params.rtol = 0.0;
  s.normal_speed = 0.56;
  const auto r = simulate_binary_collision(s);
  EXPECT_NEAR(r.restitution, 0.84, 0.01);
}

TEST(BinaryCollision, FigureEightPeakForceRatio) {
  // Fig. 8: at V = 0.56 m/s the nonlinear (Hertz, K_n = 2.24e9) peak force is about ten times
  // the linear one for 4.8 mm beads. "About ten": we accept 7..13.
  auto lin = linear_glass("dopri5");
  BinaryCollisionSetup nl = lin;
  nl.params.normal_model = "hertz";
  const auto rl = simulate_binary_collision(lin);
  const auto rn = simulate_binary_collision(nl);
  const double ratio = rn.peak_force / rl.peak_force;
  EXPECT_GT(ratio, 7.0);
  EXPECT_LT(ratio, 13.0);
  EXPECT_LT(rn.contact_time, rl.contact_time);  // "a much shorter duration"
}

TEST(BinaryCollision, GrossSlidingMatchesWalton) {
  // Oblique impact that slides throughout (V_t/V_n = 5, large tangential stiffness/damping):
  // the contact-point tangential velocity changes by mu (1+e)(1+1/kappa) V_n, i.e.
  // beta = -1 + mu (1+e)(1+1/kappa) V_n/V_t (Walton; SPEC §1 Eq. 6), with e = 1 (undamped Hertz,
  // F_n >= 0 throughout so the Coulomb cap integrates to mu times the normal impulse).
  for (const char* tang : {"viscous_coulomb", "mindlin"}) {
    for (const char* integ : {"verlet", "dopri5"}) {
      // Slow impact (0.02 m/s): the spheres slide past each other by only V_t t_c ~ 3e-4 sigma,
      // so the contact normal turns by ~3e-4 rad and the instantaneous-collision rule applies.
      auto s = hertz_elastic(integ, 0.02);
      s.params.tangential_model = tang;
      s.params.mu = 0.3;
      s.params.gamma_s = 1e9;  // viscous_coulomb: always on the cap
      s.tangential_speed = 0.1;
      const auto r = simulate_binary_collision(s);
      ASSERT_TRUE(r.separated);
      const double beta = -1.0 + 0.3 * 2.0 * (1.0 + 1.0 / 0.4) / 5.0;
      // Verlet's O(dt^2) impulse error at dt = t_c/100 and the few steps of sticking at first
      // touch (Mindlin, k_t -> 0 as delta -> 0): 2e-3 absolute on beta ~ -0.58.
      EXPECT_NEAR(r.tangential_restitution, beta, 2e-3) << tang << " " << integ;
      EXPECT_NEAR(r.restitution, 1.0, 2e-3) << tang << " " << integ;
    }
  }
}

TEST(BinaryCollision, ZeroTangentialVelocityStaysFinite) {
  for (const char* tang : {"viscous_coulomb", "eq20", "mindlin"}) {
    auto s = linear_glass("verlet");
    s.params.tangential_model = tang;
    s.params.mu = 0.4;
    const auto r = simulate_binary_collision(s);
    ASSERT_TRUE(r.separated) << tang;
    EXPECT_TRUE(std::isfinite(r.contact_time));
    EXPECT_EQ(r.final_spin.norm(), 0.0) << tang;  // head-on, no slip: no torque at all
    EXPECT_EQ(r.final_velocity[0], 0.0) << tang;
  }
}

TEST(BinaryCollision, EnergyNeverGrowsWithDamping) {
  for (const char* tang : {"none", "eq20", "mindlin"}) {
    BinaryCollisionSetup s;
    s.params.normal_model = "hertz";
    s.params.tangential_model = tang;
    s.params.mu = 0.4;
    s.params.rtol = 0.0;
    s.normal_speed = 1.0;
    s.tangential_speed = 0.7;
    s.spin = 50.0;
    const auto r = simulate_binary_collision(s);
    EXPECT_LT(r.energy_final, r.energy_initial) << tang;
  }
}

/// Slope of log|dE| against log dt by least squares.
double order(const std::vector<double>& dt, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(dt.size());
  for (std::size_t i = 0; i < dt.size(); ++i) {
    const double x = std::log(dt[i]), y = std::log(err[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

TEST(BinaryCollision, UndampedEnergyErrorOrder) {
  // Inside a contact (start at half the maximum overlap, stop before separation) the dynamics is
  // smooth, so the energy error at a fixed time scales as dt^p with p the integrator's order:
  // Verlet 2, Dormand-Prince 5 (global error of the 5th-order solution). Fit over a factor 8 of
  // dt; +-0.3 covers the pre-asymptotic curvature of the fitted range.
  for (const char* normal : {"linear", "hertz"}) {
    for (const char* integ : {"verlet", "dopri5"}) {
      const bool dp = std::string(integ) == "dopri5";
      std::vector<double> dts, errs;
      // Soft springs (k_n = 600 kg/s^2, K_n = 2.24e7 Pa m^1/2) at 2 m/s: overlaps of a few % of
      // sigma, so the overlap (a difference of O(sigma) positions) keeps ~14 digits and the
      // round-off floor (~1e-14) stays below the DP5 errors of the fitted range.
      auto s = hertz_elastic(integ, 2.0);
      s.params.normal_model = normal;
      s.params.gamma_n = 0.0;
      s.params.kn = 600.0;
      s.params.hertz_kn = 2.24e7;
      const bool lin = std::string(normal) == "linear";
      const auto hz = contact::hertz_collision(0.5 * kMass, 2.24e7, 2.0);
      const double tc =
          lin ? contact::linear_kelvin_collision(600.0, 0.0, 0.5 * kMass).contact_time
              : hz.contact_time;
      const double dmax = lin ? 2.0 / std::sqrt(2.0 * 600.0 / kMass) : hz.max_overlap;
      s.initial_overlap = 0.3 * dmax;
      s.stop_time = 0.4 * tc;  // still in contact (t_c from delta = 0 is longer)
      s.record_curve = false;
      for (int k : {0, 1, 2, 3}) {
        const double dt = s.stop_time / ((dp ? 16.0 : 40.0) * std::pow(2.0, k));
        s.params.dt = dt;
        const auto r = simulate_binary_collision(s);
        dts.push_back(dt);
        errs.push_back(std::abs(r.energy_final / r.energy_initial - 1.0));
      }
      const double p = order(dts, errs);
      EXPECT_NEAR(p, dp ? 5.0 : 2.0, 0.3) << normal << " " << integ << " errs " << errs[0] << " "
                                            << errs[3];
    }
  }
}

TEST(BinaryCollision, AdaptiveDopri5MatchesHertz) {
  auto s = hertz_elastic("dopri5", 1.0);
  s.params.rtol = 1e-8;
  s.params.atol = 1e-12;
  const auto r = simulate_binary_collision(s);
  const double tc = contact::hertz_collision(0.5 * kMass, 2.24e9, 1.0).contact_time;
  ASSERT_TRUE(r.separated);
  EXPECT_NEAR(r.contact_time / tc, 1.0, 1e-4);  // tolerance-controlled; 1e-4 >> rtol 1e-8
  EXPECT_NEAR(r.restitution, 1.0, 1e-5);
}

TEST(BinaryCollision, UnresolvedContactIsAnErrorNamingTheTimeStep) {
  // dt = 1 s against t_c = 1.1e-4 s used to report e = 7.64 for a dissipative law.
  auto s = linear_glass("verlet");
  s.params.dt = 1.0;
  try {
    (void)simulate_binary_collision(s);
    FAIL() << "no error for dt = 1 s";
  } catch (const core::SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("time step is too large"), std::string::npos) << e.what();
  }
  // The same for an elastic law (e = 1 exactly; the energy must not grow).
  auto h = hertz_elastic("verlet", 1.0);
  h.params.dt = 1e-3;
  EXPECT_THROW((void)simulate_binary_collision(h), core::SimulationError);
  // A resolved contact is unaffected.
  s.params.dt = 0.0;
  EXPECT_LT(simulate_binary_collision(s).restitution, 1.0);
}

TEST(BinaryCollision, NonFiniteInputsAreRejected) {
  auto s = linear_glass("verlet");
  s.normal_speed = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)simulate_binary_collision(s), core::SceneError);
  s = linear_glass("verlet");
  s.tangential_speed = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)simulate_binary_collision(s), core::SceneError);
  s = linear_glass("verlet");
  s.diameter = 1e30;
  EXPECT_THROW((void)simulate_binary_collision(s), core::SceneError);
}

TEST(DemParams, RangesCatchNonFiniteAndNegativeValues) {
  const auto expect_key = [](core::DemParams p, const std::string& key) {
    try {
      validate_params(p);
      ADD_FAILURE() << "no error for " << key;
    } catch (const core::SceneError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find("allowed range"), std::string::npos) << e.what();
    }
  };
  core::DemParams p;
  p.dt_fraction_of_tc = std::numeric_limits<double>::infinity();
  expect_key(p, "dem.dt_fraction_of_tc");
  p = {};
  p.hertz_gn_a1 = -1.0;
  expect_key(p, "dem.hertz_gn_a1");
  p = {};
  p.hertz_gn_a2 = -0.063;
  expect_key(p, "dem.hertz_gn_a2");
  p = {};
  p.tangential_damping_ratio = std::numeric_limits<double>::quiet_NaN();
  expect_key(p, "dem.tangential_damping_ratio");
  p = {};
  p.atol = std::numeric_limits<double>::infinity();
  expect_key(p, "dem.atol");
  p = {};
  p.hertz_gn_v0 = std::numeric_limits<double>::infinity();
  expect_key(p, "dem.hertz_gn_v0");
  // A step that cannot cover a time unit in 1e9 steps is refused by reduce().
  p = {};
  p.dt = 1e-30;
  core::UnitSystem u;
  u.length = 4.8e-3;
  u.mass = 1e-4;
  u.time = 0.05;
  try {
    (void)reduce(p, u);
    ADD_FAILURE() << "no error for dt = 1e-30 s";
  } catch (const core::SceneError& e) {
    EXPECT_EQ(e.key(), "dem.dt") << e.what();
  }
}

}  // namespace
}  // namespace granular::dem
