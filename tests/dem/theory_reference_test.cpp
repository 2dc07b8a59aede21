// The DEM binary harness against the independent theory/ reference (closed forms and the
// ARKODE two-body ODE of theory/contact.hpp, written separately). Tier T2 (validation).
#include <gtest/gtest.h>

#include "sim/dem/binary_collision.hpp"
#include "theory/contact.hpp"

namespace granular::dem {
namespace {

TEST(TheoryReference, DampedHertzImpact) {
  const double sigma = 4.8e-3, rho = 2500.0, v = 0.56;
  const double m = theory::sphere_mass(rho, sigma);
  theory::HertzDampingCoefficient g;
  g.reference_speed = 0.5;  // the engine's default hertz_gn_v0
  const auto ref = theory::integrate_contact(theory::damped_hertz_law(2.24e9, g), 0.5 * m, v);
  for (const char* integ : {"verlet", "dopri5"}) {
    BinaryCollisionSetup s;
    s.params.normal_model = "hertz";
    s.params.integrator = integ;
    s.params.rtol = std::string(integ) == "dopri5" ? 1e-9 : 0.0;
    s.params.atol = 1e-13;
    s.normal_speed = v;
    const auto r = simulate_binary_collision(s);
    // Adaptive DP5 at rtol 1e-9: 1e-6; Verlet at t_c/100: its first-order dashpot error
    // (~1e-3 on e, see binary_collision_test) and O(dt^2) on t_c: 3e-3.
    const double tol = std::string(integ) == "dopri5" ? 1e-6 : 3e-3;
    EXPECT_NEAR(r.contact_time / ref.contact_time, 1.0, tol) << integ;
    EXPECT_NEAR(r.restitution / ref.restitution, 1.0, tol) << integ;
    EXPECT_NEAR(r.peak_force / ref.peak_force, 1.0, std::max(tol, 1e-4)) << integ;  // sampled peak
  }
}

TEST(TheoryReference, LinearClosedForm) {
  const double m = theory::sphere_mass(2500.0, 4.8e-3);
  const auto ref = theory::linear_spring_dashpot(6e4, 3162.0, m);
  BinaryCollisionSetup s;
  s.params.integrator = "dopri5";
  s.params.rtol = 1e-10;
  s.params.atol = 1e-14;
  s.normal_speed = 0.56;
  const auto r = simulate_binary_collision(s);
  EXPECT_NEAR(r.contact_time / ref.contact_time, 1.0, 1e-6);  // tolerance-controlled
  EXPECT_NEAR(r.restitution / ref.restitution, 1.0, 1e-6);
}

}  // namespace
}  // namespace granular::dem
