// Unit tests (tier T0) of the stateless contact kernels. Tolerances: rel 1e-12 for exact
// algebraic identities (a few roundings of O(1) numbers), else stated.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/dem/contact/contact_model.hpp"
#include "sim/dem/model_params.hpp"

namespace granular::dem::contact {
namespace {

using core::Vec3;

TEST(LinearKelvin, PaperGlassNumbers) {
  // Paper (Sec. II B): sigma 4.8 mm, rho 2500 kg/m^3, k_n 6e4 kg/s^2, gamma_n 3162 1/s
  // -> t_c ~ 1.1e-4 s, e = 0.84. Pair: reduced mass m/2, c = m gamma_n/2.
  const double m = 2500.0 * core::kPi * std::pow(4.8e-3, 3) / 6.0;
  const auto c = linear_kelvin_collision(6e4, 0.5 * m * 3162.0, 0.5 * m);
  const double tc_paper = core::kPi / std::sqrt(2.0 * 6e4 / m - 3162.0 * 3162.0 / 4.0);
  EXPECT_NEAR(c.contact_time, tc_paper, 1e-12 * tc_paper);
  EXPECT_NEAR(c.restitution, std::exp(-3162.0 * tc_paper / 2.0), 1e-12);
  // The brief's rounded figures: t_c = 1.09e-4 s, e = 0.841 (3 significant digits).
  EXPECT_NEAR(c.contact_time, 1.09e-4, 0.005e-4);
  EXPECT_NEAR(c.restitution, 0.841, 0.0005);
}

TEST(LinearKelvin, Overdamped) {
  const auto c = linear_kelvin_collision(1.0, 10.0, 1.0);
  EXPECT_FALSE(std::isfinite(c.contact_time));
  EXPECT_EQ(c.restitution, 0.0);
}

TEST(Hertz, TimePrefactor) {
  // 2 (5/4)^(2/5) (2/5) B(2/5, 1/2) = 3.2181 (SPEC §2, 4 digits given).
  EXPECT_NEAR(hertz_time_prefactor(), 3.2181, 5e-5);
}

TEST(Hertz, EnergyBalanceAtMaxOverlap) {
  // (1/2) mu V^2 = (2/5) K delta_max^(5/2): exact identity of the closed form.
  const double mu = 0.5, k = 3.7e5, v = 0.8;
  const auto c = hertz_collision(mu, k, v);
  EXPECT_NEAR(0.5 * mu * v * v, 0.4 * k * std::pow(c.max_overlap, 2.5), 1e-12);
  EXPECT_NEAR(c.peak_force, k * std::pow(c.max_overlap, 1.5), 1e-12 * c.peak_force);
  EXPECT_NEAR(hertz_force(c.max_overlap, 0.0, k, 1.0), c.peak_force, 1e-12 * c.peak_force);
}

TEST(ImpactDamping, PowerLaw) {
  const PowerLawDamping g{1.36, 0.6, 0.063, 2.8, 0.5};
  EXPECT_NEAR(g(0.5), 1.36 + 0.063, 1e-14);
  EXPECT_NEAR(g(-1.0), 1.36 * std::pow(2.0, 0.6) + 0.063 * std::pow(2.0, 2.8), 1e-13);
  EXPECT_EQ(g(0.0), 0.0);
  const PowerLawDamping negative{-1.0, 0.0, 0.0, 0.0, 1.0};
  EXPECT_EQ(negative(2.0), 0.0);  // clipped: a damping never injects energy
}

TEST(ViscousCoulomb, ZeroTangentialVelocity) {
  const Vec3 f = viscous_coulomb_force(Vec3::Zero(), 5.0, 0.4, 1.0);
  EXPECT_TRUE(f.allFinite());
  EXPECT_EQ(f.norm(), 0.0);
}

TEST(ViscousCoulomb, CapAndTension) {
  const Vec3 vt(3.0, -4.0, 0.0);
  const Vec3 stick = viscous_coulomb_force(vt, 0.01, 0.5, 10.0);
  EXPECT_NEAR((stick + 0.01 * vt).norm(), 0.0, 1e-15);
  const Vec3 slide = viscous_coulomb_force(vt, 100.0, 0.5, 10.0);
  EXPECT_NEAR(slide.norm(), 5.0, 1e-12);                       // mu F_n
  EXPECT_NEAR(slide.dot(vt) / (slide.norm() * vt.norm()), -1.0, 1e-12);  // opposes slip
  EXPECT_EQ(viscous_coulomb_force(vt, 100.0, 0.5, -2.0).norm(), 0.0);  // tensile: no friction
}

TEST(Mindlin, StiffnessRatio) {
  EXPECT_NEAR(mindlin_stiffness_ratio(0.0), 1.0, 1e-15);
  EXPECT_NEAR(mindlin_stiffness_ratio(0.25), 1.5 / 1.75, 1e-15);
}

TEST(Mindlin, SpringProjectionKeepsLength) {
  const Vec3 n = Vec3(1.0, 2.0, 2.0).normalized();
  const Vec3 xi(0.3, -0.1, 0.7);
  const Vec3 p = project_spring(xi, n);
  EXPECT_NEAR(p.dot(n), 0.0, 1e-15);
  EXPECT_NEAR(p.norm(), xi.norm(), 1e-15);
  EXPECT_EQ(project_spring(Vec3::Zero(), n).norm(), 0.0);
  EXPECT_EQ(project_spring(n, n).norm(), 0.0);  // spring along the normal: no tangential part
}

TEST(Mindlin, StepSticksThenSlides) {
  const Vec3 n(0.0, 0.0, 1.0), vt(1.0, 0.0, 0.0);
  // Sticking: F = -k xi' with xi' = V_t dt, below the cap.
  const auto s = mindlin_step(Vec3::Zero(), n, vt, 100.0, 0.0, 0.5, 10.0, 0.01);
  EXPECT_NEAR(s.xi[0], 0.01, 1e-15);
  EXPECT_NEAR(s.force[0], -1.0, 1e-13);
  // Sliding: force on the cap, spring rescaled so that k xi carries it.
  const auto g = mindlin_step(Vec3(0.2, 0.0, 0.0), n, vt, 100.0, 0.0, 0.5, 10.0, 0.01);
  EXPECT_NEAR(g.force.norm(), 5.0, 1e-12);
  EXPECT_NEAR(g.xi[0], 0.05, 1e-14);
  // Zero slip and zero stiffness (first touch of a Hertz-Mindlin contact): finite, zero.
  const auto z = mindlin_step(Vec3::Zero(), n, Vec3::Zero(), 0.0, 0.0, 0.5, 0.0, 0.01);
  EXPECT_TRUE(z.force.allFinite());
  EXPECT_TRUE(z.xi.allFinite());
  const auto r = mindlin_rate(Vec3(0.2, 0.0, 0.0), n, vt, 100.0, 0.0, 0.5, 10.0);
  EXPECT_NEAR(r.force.norm(), 5.0, 1e-12);  // capped in the stage
  EXPECT_EQ(r.xi, vt);                      // rate = slip; the cone projection follows the step
}

TEST(ContactModel, TorqueAndForceDirections) {
  // Head-on with slip along x: normal force repulsive, friction opposes slip of i.
  ContactModel<LinearNormal, ViscousCoulomb> m{{1000.0, 1.0}, {10.0, 0.5}};
  const Vec3 k(0.0, 0.0, 1.0);
  const Vec3 v(0.2, 0.0, 1.0);  // i approaches j and slides along +x
  const auto f = m.evaluate<SpringMode::kStep>(k, 0.01, v, 1.0, Vec3::Zero(), 0.0);
  EXPECT_NEAR(f.fn, 1000.0 * 0.01 + 1.0 * 1.0, 1e-12);
  EXPECT_LT(f.ft[0], 0.0);
  EXPECT_NEAR(f.ft.norm(), 2.0, 1e-12);  // -eta V_t = -2 e_x, below the cap 0.5 * 11
}

TEST(ModelParams, ReducedUnitsRoundTrip) {
  core::DemParams p;
  p.normal_model = "hertz";
  core::UnitSystem u{4.8e-3, 1.4476e-4, 0.05};
  const auto r = reduce(p, u);
  EXPECT_NEAR(r.hertz.kn, p.hertz_kn * std::sqrt(u.length) * u.time * u.time / u.mass,
              1e-12 * r.hertz.kn);
  EXPECT_NEAR(r.linear.c, 0.5 * p.gamma_n * u.time, 1e-12);
  // A reduced force at a reduced overlap equals the SI force in force units m sigma/t^2.
  const double delta = 1e-3;
  const double f_si = p.hertz_kn * std::pow(delta * u.length, 1.5);
  const double f_red = r.hertz.kn * std::pow(delta, 1.5);
  EXPECT_NEAR(f_red * u.mass * u.length / (u.time * u.time), f_si, 1e-12 * f_si);
  // G_n(V) in kg/s at V in m/s, against the reduced law at the reduced speed.
  const double v_si = 1.3;
  const double g_si = p.hertz_gn_a1 * std::pow(v_si / p.hertz_gn_v0, p.hertz_gn_p1) +
                      p.hertz_gn_a2 * std::pow(v_si / p.hertz_gn_v0, p.hertz_gn_p2);
  EXPECT_NEAR(r.hertz.damping(v_si * u.time / u.length) * u.mass / u.time, g_si, 1e-12 * g_si);
}

TEST(ModelParams, RejectsBadValues) {
  core::DemParams p;
  p.normal_model = "hooke";
  EXPECT_THROW(validate_params(p), core::SceneError);
  p = {};
  p.tangential_model = "mindlin";
  p.mu = 0.0;
  EXPECT_THROW(validate_params(p), core::SceneError);
  p = {};
  p.skin = -1.0;
  EXPECT_THROW(validate_params(p), core::SceneError);
}

}  // namespace
}  // namespace granular::dem::contact
