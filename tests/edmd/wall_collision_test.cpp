// Tier T0 (unit): rough-sphere collision with an infinitely massive wall particle,
// sim/edmd/wall_collision.hpp.
//
// Independent reference: the general two-body impulse rule for unequal masses, diameters and
// moments of inertia, written here from the impulse-momentum equations (not from the
// eta1/eta2 shortcut of the kernel): V_n' = -e V_n and V_t' = -beta V_t are imposed on the
// contact-point velocity, and the Coulomb limit is |J_t| = mu |J_n|. With the partner's mass
// (and moment of inertia) 1e12 times larger it must reproduce the wall rule.
//
// Tolerances: exact identities of the rule (restitution of V, energy balance, angular
// momentum) hold to rounding, a few ulp of the largest term: relative 1e-13 (we use O(10)
// double operations on O(1) numbers, each rounding at 1.1e-16). The wall limit differs from
// the finite-mass rule by O(m/M) = 1e-12 relative, hence 1e-10 there.
#include "sim/edmd/wall_collision.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "sim/core/vec.hpp"

namespace {

using granular::core::Vec3;
using granular::edmd::wall_collision;
using granular::edmd::wall_contact_normal;
using granular::edmd::wall_tangential_restitution;

constexpr double kRoundingRel = 1e-13;

struct Body {
  double m, sigma, kappa;  // mass, diameter, I = kappa m sigma^2 / 4
  Vec3 v, w;               // velocity, spin
  [[nodiscard]] double inertia() const { return kappa * m * sigma * sigma / 4.0; }
};

struct TwoBodyChange {
  Vec3 dv1, dw1, dv2, dw2;
  double beta;
};

// General rough-sphere collision (Walton 1993; Lun & Bent 1994) of bodies 1 and 2, k from 1
// to 2. Body 1 gets -J at x1 + (s1/2) k, body 2 gets +J at x2 - (s2/2) k.
TwoBodyChange general_collision(const Vec3& k, const Body& b1, const Body& b2, double e, double mu,
                                double beta0) {
  const Vec3 V = b1.v - b2.v - (0.5 * b1.sigma) * k.cross(b1.w) - (0.5 * b2.sigma) * k.cross(b2.w);
  const double vn = k.dot(V);
  const Vec3 vt = V - vn * k;
  // Normal: dV_n = -J_n (1/m1 + 1/m2) = -(1 + e) V_n.
  const double m_star = b1.m / (1.0 + b1.m / b2.m);
  // Tangential: dV_t = -J_t (1/m1 + 1/m2) - (s1^2/(4 I1) + s2^2/(4 I2)) J_t = -(1 + beta) V_t.
  const double compliance = 1.0 / b1.m + 1.0 / b2.m + b1.sigma * b1.sigma / (4.0 * b1.inertia()) +
                            b2.sigma * b2.sigma / (4.0 * b2.inertia());
  double beta = beta0;
  if (vt.norm() > 0.0) {
    // Coulomb limit |J_t| = mu J_n: (1 + beta) |V_t| / compliance = mu m* (1 + e) V_n.
    beta = std::min(beta0, -1.0 + mu * m_star * (1.0 + e) * compliance * vn / vt.norm());
  }
  const Vec3 J = (m_star * (1.0 + e) * vn) * k + ((1.0 + beta) / compliance) * vt;
  TwoBodyChange c;
  c.dv1 = -J / b1.m;
  c.dv2 = J / b2.m;
  c.dw1 = ((0.5 * b1.sigma) * k).cross(-J) / b1.inertia();
  c.dw2 = ((-0.5 * b2.sigma) * k).cross(J) / b2.inertia();
  c.beta = beta;
  return c;
}

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  return Vec3(n01(rng), n01(rng), n01(rng)).normalized();
}

struct Params {
  double e, mu, beta0, kappa, sigma;
};

// A random approaching state: free sphere, wall particle of diameter sigma_w moving along x.
struct State {
  Vec3 k, v, w, v_wall;
};

State random_state(std::mt19937_64& rng, double sigma) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.k = random_unit(rng);
  s.v_wall = Vec3(u(rng) > 0 ? 0.7 : -0.7, 0.0, 0.0);  // +-V_w along the flow direction
  do {
    s.v = Vec3(u(rng), u(rng), u(rng));
    s.w = (3.0 / sigma) * Vec3(u(rng), u(rng), u(rng));
  } while (s.k.dot((s.v - s.v_wall) - (0.5 * sigma) * s.k.cross(s.w)) < 0.05);
  return s;
}

Params random_params(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01;
  return {u01(rng), 1.5 * u01(rng) * u01(rng), -1.0 + 2.0 * u01(rng), 0.2 + 0.8 * u01(rng),
          0.5 + 2.0 * u01(rng)};
}

Vec3 contact_velocity(const State& s, const Vec3& v, const Vec3& w, double sigma) {
  return (v - s.v_wall) - (0.5 * sigma) * s.k.cross(w);
}

TEST(WallCollision, GeneralRuleReproducesSpecForEqualSpheres) {
  // Sanity check of the test's reference: equal bodies give SPEC §1,
  // J/m = eta1 V_n + eta2 V_t, dw = -(2 eta2/(kappa sigma)) k x V_t on both.
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200; ++i) {
    const Params p = random_params(rng);
    const State s = random_state(rng, p.sigma);
    const Body b1{1.3, p.sigma, p.kappa, s.v, s.w};
    const Body b2{1.3, p.sigma, p.kappa, s.v_wall, Vec3(0.2, -0.1, 0.4)};
    const TwoBodyChange c = general_collision(s.k, b1, b2, p.e, p.mu, p.beta0);
    const Vec3 V = b1.v - b2.v - (0.5 * p.sigma) * s.k.cross(b1.w + b2.w);
    const Vec3 Vn = s.k.dot(V) * s.k;
    const Vec3 Vt = V - Vn;
    const double beta =
        std::min(p.beta0, -1.0 + p.mu * (1 + p.e) * (1 + 1 / p.kappa) * Vn.norm() / Vt.norm());
    const double eta1 = (1 + p.e) / 2, eta2 = (1 + beta) * p.kappa / (2 * (1 + p.kappa));
    const Vec3 j = eta1 * Vn + eta2 * Vt;
    const Vec3 dw = (-2 * eta2 / (p.kappa * p.sigma)) * s.k.cross(Vt);
    EXPECT_NEAR(c.beta, beta, kRoundingRel);
    EXPECT_LE((c.dv1 + j).norm(), kRoundingRel * V.norm());
    EXPECT_LE((c.dv2 - j).norm(), kRoundingRel * V.norm());
    EXPECT_LE((c.dw1 - dw).norm(), kRoundingRel * V.norm() / p.sigma);
    EXPECT_LE((c.dw2 - dw).norm(), kRoundingRel * V.norm() / p.sigma);
  }
}

TEST(WallCollision, EqualsInfiniteMassLimitOfGeneralRule) {
  // Partner mass ratio 1e12 (its moment of inertia grows with it), no partner spin, wall
  // diameters sigma_w in {sigma/2, sigma, 2 sigma}; both sticking and sliding contacts occur.
  std::mt19937_64 rng(12);
  int sliding = 0, sticking = 0;
  for (int i = 0; i < 3000; ++i) {
    const Params p = random_params(rng);
    const State s = random_state(rng, p.sigma);
    const double sigma_w = p.sigma * (i % 3 == 0 ? 0.5 : (i % 3 == 1 ? 1.0 : 2.0));
    const Body free{2.1, p.sigma, p.kappa, s.v, s.w};
    const Body wall{2.1e12, sigma_w, 0.4, s.v_wall, Vec3::Zero()};
    const TwoBodyChange ref = general_collision(s.k, free, wall, p.e, p.mu, p.beta0);
    const auto got = wall_collision(s.k, s.v, s.w, s.v_wall, p.e, p.mu, p.beta0, p.kappa, p.sigma);
    const double scale = (s.v - s.v_wall).norm() + p.sigma * s.w.norm();
    EXPECT_LE((got.dv - ref.dv1).norm(), 1e-10 * scale) << "case " << i;
    EXPECT_LE((got.domega - ref.dw1).norm(), 1e-10 * scale / p.sigma) << "case " << i;
    (ref.beta < p.beta0 ? sliding : sticking) += 1;
  }
  EXPECT_GE(sliding, 300);
  EXPECT_GE(sticking, 300);
}

TEST(WallCollision, RestitutionOfContactVelocity) {
  // V_n' = -e V_n and V_t' = -beta V_t, with V' built from the updated v, omega.
  std::mt19937_64 rng(13);
  for (int i = 0; i < 2000; ++i) {
    const Params p = random_params(rng);
    const State s = random_state(rng, p.sigma);
    const auto c = wall_collision(s.k, s.v, s.w, s.v_wall, p.e, p.mu, p.beta0, p.kappa, p.sigma);
    const Vec3 V = contact_velocity(s, s.v, s.w, p.sigma);
    const Vec3 V1 = contact_velocity(s, s.v + c.dv, s.w + c.domega, p.sigma);
    const double vn = s.k.dot(V);
    const Vec3 vt = V - vn * s.k;
    const double beta = wall_tangential_restitution(p.e, p.mu, p.beta0, p.kappa, vn, vt.norm());
    EXPECT_NEAR(s.k.dot(V1), -p.e * vn, kRoundingRel * V.norm());
    EXPECT_LE(((V1 - s.k.dot(V1) * s.k) + beta * vt).norm(), kRoundingRel * V.norm());
  }
}

TEST(WallCollision, CoulombLimitHoldsForInfiniteMass) {
  // The sliding branch keeps the equal-sphere factor (1 + 1/kappa): with J = -m dv,
  // |J_t| = mu |J_n| exactly when beta < beta0 (sliding) and |J_t| <= mu |J_n| otherwise.
  std::mt19937_64 rng(14);
  int sliding = 0;
  for (int i = 0; i < 2000; ++i) {
    const Params p = random_params(rng);
    const State s = random_state(rng, p.sigma);
    const auto c = wall_collision(s.k, s.v, s.w, s.v_wall, p.e, p.mu, p.beta0, p.kappa, p.sigma);
    const Vec3 V = contact_velocity(s, s.v, s.w, p.sigma);
    const double vn = s.k.dot(V);
    const double beta =
        wall_tangential_restitution(p.e, p.mu, p.beta0, p.kappa, vn, (V - vn * s.k).norm());
    const double jn = std::abs(s.k.dot(c.dv));
    const double jt = (c.dv - s.k.dot(c.dv) * s.k).norm();
    if (beta < p.beta0) {
      ++sliding;
      EXPECT_NEAR(jt, p.mu * jn, kRoundingRel * V.norm());
    } else {
      EXPECT_LE(jt, p.mu * jn + kRoundingRel * V.norm());
    }
  }
  EXPECT_GE(sliding, 300);
}

TEST(WallCollision, EnergyBalanceInWallFrame) {
  // E = m/2 |v - V_w|^2 + I/2 |omega|^2. Elastic (e = 1) with beta = -1 (mu = 0, smooth) or
  // beta = +1 (beta0 = 1 and mu large enough to stick): conserved. General parameters:
  // dE = -(m/2)(1-e^2)V_n^2 - (m/2)(kappa/(1+kappa))(1-beta^2)|V_t|^2.
  std::mt19937_64 rng(15);
  const double m = 0.83;
  const auto energy = [&](const State& s, const Vec3& v, const Vec3& w, const Params& p) {
    const double inertia = p.kappa * m * p.sigma * p.sigma / 4.0;
    return 0.5 * m * (v - s.v_wall).squaredNorm() + 0.5 * inertia * w.squaredNorm();
  };
  for (int i = 0; i < 2000; ++i) {
    const Params random = random_params(rng);
    const State s = random_state(rng, random.sigma);
    const double e0 = energy(s, s.v, s.w, random);
    for (const int mode : {0, 1, 2}) {
      Params p = random;
      if (mode == 0) p = {1.0, 0.0, p.beta0, p.kappa, p.sigma};  // smooth elastic, beta = -1
      if (mode == 1) p = {1.0, 1e8, 1.0, p.kappa, p.sigma};      // perfectly rough, beta = +1
      const auto c = wall_collision(s.k, s.v, s.w, s.v_wall, p.e, p.mu, p.beta0, p.kappa, p.sigma);
      const Vec3 V = contact_velocity(s, s.v, s.w, p.sigma);
      const double vn = s.k.dot(V);
      const double vt2 = (V - vn * s.k).squaredNorm();
      const double beta =
          wall_tangential_restitution(p.e, p.mu, p.beta0, p.kappa, vn, std::sqrt(vt2));
      const double de = -0.5 * m * (1 - p.e * p.e) * vn * vn -
                        0.5 * m * (p.kappa / (1 + p.kappa)) * (1 - beta * beta) * vt2;
      if (mode < 2) {
        ASSERT_EQ(de, 0.0) << "mode " << mode << " beta " << beta;
      }
      EXPECT_NEAR(energy(s, s.v + c.dv, s.w + c.domega, p) - e0, de, kRoundingRel * e0);
      if (mode == 0) {
        EXPECT_EQ(c.domega, Vec3::Zero());  // smooth: spins never change
      }
    }
  }
}

TEST(WallCollision, AngularMomentumAboutContactPointConserved) {
  // The impulse acts at the contact point x_c = x + (sigma/2) k, so the sphere's angular
  // momentum about x_c, L = I omega + m (x - x_c) x v, is unchanged.
  std::mt19937_64 rng(16);
  const double m = 1.7;
  for (int i = 0; i < 2000; ++i) {
    const Params p = random_params(rng);
    const State s = random_state(rng, p.sigma);
    const double inertia = p.kappa * m * p.sigma * p.sigma / 4.0;
    const Vec3 arm = -(0.5 * p.sigma) * s.k;
    const auto c = wall_collision(s.k, s.v, s.w, s.v_wall, p.e, p.mu, p.beta0, p.kappa, p.sigma);
    const Vec3 l0 = inertia * s.w + m * arm.cross(s.v);
    const Vec3 l1 = inertia * (s.w + c.domega) + m * arm.cross(s.v + c.dv);
    EXPECT_LE((l1 - l0).norm(), kRoundingRel * m * p.sigma * (s.v.norm() + p.sigma * s.w.norm()));
  }
}

TEST(WallCollision, GalileanInvarianceAndWallSpeedSign) {
  // Only v - V_w matters; a wall moving at +V_w along x hits a resting sphere like a resting
  // wall hits a sphere moving at -V_w.
  const Vec3 k = Vec3(0.3, -0.2, 1.0).normalized();
  const Vec3 v(0.1, 0.2, 0.9), w(1.0, -2.0, 0.5), vw(0.8, 0, 0);
  const auto a = wall_collision(k, v, w, vw, 0.9, 0.3, 0.4, 0.4, 1.0);
  const auto b = wall_collision(k, v - vw, w, Vec3::Zero(), 0.9, 0.3, 0.4, 0.4, 1.0);
  EXPECT_LE((a.dv - b.dv).norm(), kRoundingRel);
  EXPECT_LE((a.domega - b.domega).norm(), kRoundingRel);
  const auto c = wall_collision(k, Vec3::Zero(), Vec3::Zero(), vw, 0.9, 0.3, 0.4, 0.4, 1.0);
  const auto d = wall_collision(k, -vw, Vec3::Zero(), Vec3::Zero(), 0.9, 0.3, 0.4, 0.4, 1.0);
  EXPECT_EQ(c.dv, d.dv);
  EXPECT_EQ(c.domega, d.domega);
}

TEST(WallCollision, NoImpulseUnlessApproaching) {
  const Vec3 k(0, 0, 1);
  const auto receding =
      wall_collision(k, Vec3(0.3, 0, -1), Vec3(0, 1, 0), Vec3::Zero(), 0.8, 0.5, 0.4, 0.4, 1.0);
  EXPECT_EQ(receding.dv, Vec3::Zero());
  EXPECT_EQ(receding.domega, Vec3::Zero());
  const auto grazing =
      wall_collision(k, Vec3(0.3, 0, 0), Vec3(0, 1, 0), Vec3::Zero(), 0.8, 0.5, 0.4, 0.4, 1.0);
  EXPECT_EQ(grazing.dv, Vec3::Zero());
}

TEST(WallCollision, TangentialRestitutionBranches) {
  // Smooth: beta = -1. Sticking: beta0. Sliding: -1 + mu(1+e)(1+1/kappa) V_n/V_t (values
  // chosen so the arithmetic is exact up to one rounding). No tangential motion: beta0.
  EXPECT_EQ(wall_tangential_restitution(0.9, 0.0, 0.4, 0.4, 1.0, 2.0), -1.0);
  EXPECT_EQ(wall_tangential_restitution(0.9, 10.0, 0.4, 0.4, 1.0, 2.0), 0.4);
  EXPECT_NEAR(wall_tangential_restitution(1.0, 0.1, 0.4, 0.5, 1.0, 3.0), -1.0 + 0.1 * 2 * 3 / 3,
              1e-15);
  EXPECT_EQ(wall_tangential_restitution(0.9, 0.3, 0.4, 0.4, 1.0, 0.0), 0.4);
}

TEST(WallCollision, ContactNormalForUnequalWallDiameter) {
  // Sphere (sigma = 1) touching a wall particle of sigma_w = 0.5: centres 0.75 apart; the
  // contact point x + (sigma/2) k lies sigma_w/2 from the wall centre.
  const double sigma = 1.0, sigma_w = 0.5;
  const Vec3 x(0.1, 0.2, 0.3);
  const Vec3 dir = Vec3(1, 2, -2) / 3.0;
  const Vec3 xw = x + 0.5 * (sigma + sigma_w) * dir;
  const Vec3 k = wall_contact_normal(x, xw);
  EXPECT_LE((k - dir).norm(), 4e-16);
  EXPECT_NEAR((x + 0.5 * sigma * k - xw).norm(), 0.5 * sigma_w, 4e-16);
}

}  // namespace
