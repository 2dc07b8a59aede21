// Hertz contact with constant restitution (dem.hertz_damping = "restitution"): the closed form
// alpha(e) against a direct integration of the scaled collision, and the engine's binary
// collisions against the target e at every impact speed, with both integrators (tier T2).
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "sim/core/constants.hpp"
#include "sim/dem/binary_collision.hpp"
#include "sim/dem/contact/hertz.hpp"

namespace granular::dem {
namespace {

/// x'' = -x^(3/2) - alpha x^(1/4) x' (the collision in units of its own overlap and time
/// scales, see hertz_restitution_damping); y = {x, x'}.
int scaled_rhs(double /*t*/, const double y[], double f[], void* params) {
  const double alpha = *static_cast<double*>(params);
  const double x = std::max(y[0], 0.0);
  f[0] = y[1];
  f[1] = -x * std::sqrt(x) - alpha * std::sqrt(std::sqrt(x)) * y[1];
  return GSL_SUCCESS;
}

/// Restitution of the scaled collision from x = 0, x' = 1: -x' when x returns to 0, by an
/// 8th-order Runge-Kutta (GSL rk8pd, tolerances 1e-13) and bisection of the crossing time.
double integrated_restitution(double alpha) {
  gsl_odeiv2_system sys{scaled_rhs, nullptr, 2, &alpha};
  auto state_at = [&](double t_end) {
    gsl_odeiv2_driver* d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-13, 1e-13);
    double t = 0.0;
    std::array<double, 2> y{0.0, 1.0};
    const int status = gsl_odeiv2_driver_apply(d, &t, t_end, y.data());
    gsl_odeiv2_driver_free(d);
    EXPECT_EQ(status, GSL_SUCCESS);
    return y;
  };
  // The undamped contact lasts 3.218 time units; damping shortens it. Bracket the crossing.
  double lo = 0.5, hi = 0.5;
  while (state_at(hi)[0] > 0.0) {
    lo = hi;
    hi += 0.25;
  }
  for (int k = 0; k < 60 && hi - lo > 1e-14; ++k) {
    const double mid = 0.5 * (lo + hi);
    (state_at(mid)[0] > 0.0 ? lo : hi) = mid;
  }
  return -state_at(hi)[1];
}

TEST(HertzRestitution, ClosedFormMatchesTheIntegratedCollision) {
  for (double e : {0.3, 0.5, 0.7, 0.84, 0.9, 0.95, 0.99}) {
    const double alpha = contact::hertz_restitution_damping(e);
    // The crossing is bracketed to 1e-14 and the velocity there changes by |x''| dt ~ 0: the
    // integration's own error (tolerance 1e-13 per step, ~1e4 steps) leaves ~1e-9.
    EXPECT_NEAR(integrated_restitution(alpha), e, 1e-8) << "e = " << e;
    EXPECT_NEAR(contact::hertz_restitution_of_damping(alpha), e, 1e-14);
  }
  EXPECT_DOUBLE_EQ(contact::hertz_restitution_damping(1.0), 0.0);
  // LAMMPS (29 Sep 2021, Debian 12) `damping tsuji` takes alpha = P6(e_in), a polynomial fit
  // without the factor sqrt(2) that later versions add; asked for 0.84 it gives alpha = 0.088172
  // and so, by this law, e = 0.8834 (measured with that LAMMPS: 0.883403 at 0.1-10 m/s).
  const double e_in = 0.84;
  const double p6 = 1.2728 - 4.2783 * e_in + 11.087 * std::pow(e_in, 2) -
                    22.348 * std::pow(e_in, 3) + 27.467 * std::pow(e_in, 4) -
                    18.022 * std::pow(e_in, 5) + 4.8218 * std::pow(e_in, 6);
  EXPECT_NEAR(contact::hertz_restitution_of_damping(p6), 0.883403, 2e-6);
}

BinaryCollisionSetup glass(const std::string& integrator, double e, double v, bool wall) {
  BinaryCollisionSetup s;
  s.params.normal_model = "hertz";
  s.params.hertz_damping = "restitution";
  s.params.restitution = e;
  s.params.integrator = integrator;
  s.diameter = 4.8e-3;
  s.density = 2500.0;
  s.normal_speed = v;
  s.wall = wall;
  s.record_curve = false;
  if (integrator == "verlet") {
    // Velocity Verlet evaluates the dashpot with the half-step velocity and meets the
    // delta^(1/4) factor, whose derivative is infinite at touch and release: its error in e
    // is first order in dt, 5e-5 at e = 0.3 with t_c/2000 (LAMMPS's nve/sphere gives the same).
    s.params.rtol = 0.0;
    s.params.dt_fraction_of_tc = 4000.0;
  } else {
    s.params.rtol = 1e-10;  // adaptive Dormand-Prince 5(4)
  }
  return s;
}

TEST(HertzRestitution, BinaryRestitutionIsTheTargetAtEveryImpactSpeed) {
  for (const std::string integ : {"verlet", "dopri5"}) {
    for (const bool wall : {false, true}) {
      for (double e : {0.3, 0.5, 0.7, 0.84, 0.9, 0.95, 0.99}) {
        for (double v : {0.1, 1.0, 10.0}) {
          const BinaryCollisionResult r = simulate_binary_collision(glass(integ, e, v, wall));
          ASSERT_TRUE(r.separated) << integ << " e " << e << " v " << v;
          // The tolerance, 1e-4, holds both integrators' discretisation errors above.
          EXPECT_NEAR(r.restitution, e, 1e-4)
              << integ << (wall ? " wall" : " pair") << " e " << e << " v " << v;
        }
      }
    }
  }
}

TEST(HertzRestitution, NearlyElasticContactTimeIsHertzs) {
  // As e -> 1 the damping vanishes and the contact time tends to the elastic closed form
  // T_c = 3.2181 (mu_r/K_n)^(2/5) V^(-1/5) (hertz_collision; mu_r = m/2, K_n the default
  // 2.24e9 Pa m^(1/2)). The damping shortens the contact by O(alpha): alpha = 0.0072 at
  // e = 0.99 and 0.0007 at e = 0.999, so the deviation must shrink tenfold.
  const double mass = 2500.0 * core::kPi * std::pow(4.8e-3, 3) / 6.0;
  for (double v : {0.1, 1.0, 10.0}) {
    const double tc = contact::hertz_collision(0.5 * mass, 2.24e9, v).contact_time;
    const double d99 =
        simulate_binary_collision(glass("dopri5", 0.99, v, false)).contact_time / tc - 1.0;
    const double d999 =
        simulate_binary_collision(glass("dopri5", 0.999, v, false)).contact_time / tc - 1.0;
    const double d1 =
        simulate_binary_collision(glass("dopri5", 1.0, v, false)).contact_time / tc - 1.0;
    EXPECT_LT(std::abs(d1), 1e-6) << v;  // elastic: DP5(4) at rtol 1e-10
    EXPECT_LT(std::abs(d99), 2.0 * 0.0072) << v;
    EXPECT_LT(std::abs(d999), 0.2 * std::abs(d99)) << v;
    RecordProperty("tc_deviation_e099_v" + std::to_string(v), std::to_string(d99));
  }
}

}  // namespace
}  // namespace granular::dem
