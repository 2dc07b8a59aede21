#pragma once
/// @file wall_collision.hpp
/// Collision of a free rough sphere with an infinitely massive, non-rotating wall particle
/// (the hemispheres of the paper's rough walls, Sec. IV A), a pure kernel.
///
/// Derivation from the general two-body Walton / Lun & Bent rule (Walton 1993; Lun & Bent
/// 1994; paper Eqs. 3-7). Bodies 1, 2 with masses m1, m2, diameters s1, s2 and moments of
/// inertia I_i = kappa_i m_i s_i^2/4; k is the unit vector from 1 to 2; body 1 receives the
/// impulse -J at its contact point x1 + (s1/2) k, body 2 receives +J at x2 - (s2/2) k. Then
///   dv1 = -J/m1, dv2 = J/m2,
///   dw1 = -(s1/2) k x J / I1,  dw2 = -(s2/2) k x J / I2,
/// and the contact-point velocity V = v1 - v2 - (s1/2) k x w1 - (s2/2) k x w2 changes by
///   dV = -J (1/m1 + 1/m2) - J_t (1/(kappa1 m1) + 1/(kappa2 m2))     (k x (k x J) = -J_t).
/// Imposing V_n' = -e V_n and V_t' = -beta V_t gives
///   J_n = m* (1 + e) V_n,  m* = m1 m2/(m1 + m2),
///   J_t = (1 + beta) V_t / D,  D = 1/m1 + 1/m2 + 1/(kappa1 m1) + 1/(kappa2 m2),
/// and the Coulomb limit |J_t| = mu |J_n| gives the sliding branch
///   beta = -1 + mu (1 + e) (m* D) |V_n|/|V_t|.
/// Equal spheres (m* = m/2, D = 2(1+kappa)/(kappa m)): J/m = eta1 V_n + eta2 V_t, SPEC §1.
/// Wall limit m2 -> inf, I2 -> inf (body 1 = free sphere of mass m, diameter sigma):
///   m* = m, D = (1 + 1/kappa)/m, so J/m = 2 eta1 V_n + 2 eta2 V_t and
///   dw = -(sigma/2) k x J / I = -(4 eta2/(kappa sigma)) k x V_t, as stated in SPEC §1.
/// Finding: the sliding-branch factor m* D equals 1 + 1/kappa in BOTH cases (more generally
/// for any masses when kappa1 = kappa2, and in the wall limit for any kappa), so
/// beta = min(beta0, -1 + mu (1+e)(1+1/kappa)|V_n|/|V_t|) needs no change for infinite mass;
/// only eta1, eta2 double. The wall's diameter and velocity enter only through k and V.
#include <algorithm>
#include <cmath>

#include "sim/core/vec.hpp"

namespace granular::edmd {

/// Velocity and spin changes of the free sphere in a wall-particle collision.
struct WallCollisionResult {
  core::Vec3 dv = core::Vec3::Zero();      ///< v' - v (length/time)
  core::Vec3 domega = core::Vec3::Zero();  ///< omega' - omega (1/time)
};

/// Walton's tangential restitution with the Coulomb (sliding) limit, for a sphere on an
/// infinitely massive non-rotating partner (also valid for two equal spheres, see file note):
/// \f[ \beta = \min\!\left(\beta_0,\; -1 + \mu (1+e)\left(1 + \frac1\kappa\right)
///     \frac{|V_n|}{|V_t|}\right) \f]
/// (Walton 1993; Lun & Bent 1994; paper Eq. 6). Dimensionless.
/// @param e normal restitution in [0, 1]; @param mu friction coefficient >= 0;
/// @param beta0 sticking-contact tangential restitution in [-1, 1]; @param kappa = 4I/(m sigma^2)
/// > 0; @param vn = k.V >= 0 and @param vt = |V_t| >= 0 (any common velocity unit).
/// @return beta in [-1, beta0]; beta0 when vt = 0 (then the tangential impulse vanishes anyway).
[[nodiscard]] inline double wall_tangential_restitution(double e, double mu, double beta0,
                                                        double kappa, double vn,
                                                        double vt) noexcept {
  if (!(vt > 0.0)) return beta0;
  return std::min(beta0, -1.0 + mu * (1.0 + e) * (1.0 + 1.0 / kappa) * vn / vt);
}

/// Unit normal of a free sphere at x touching a wall particle centred at x_wall: k points from
/// the free sphere to the wall particle, and the contact point is x + (sigma/2) k for any wall
/// diameter sigma_w (the centres are (sigma + sigma_w)/2 apart at contact).
[[nodiscard]] inline core::Vec3 wall_contact_normal(const core::Vec3& x, const core::Vec3& x_wall) {
  return (x_wall - x).normalized();
}

/// Collision rule of a free sphere against an infinitely massive, non-rotating wall particle
/// (derivation in the file comment; SPEC §1 "Against a wall particle"):
/// \f[ \mathbf V = (\mathbf v - \mathbf V_w) - \tfrac{\sigma}{2}\,\hat k\times\boldsymbol\omega,
///     \quad V_n = (\hat k\cdot\mathbf V)\hat k, \quad \mathbf V_t = \mathbf V - V_n, \f]
/// \f[ \Delta\mathbf v = -(2\eta_1 V_n + 2\eta_2 \mathbf V_t), \quad
///     \Delta\boldsymbol\omega = -\frac{4\eta_2}{\kappa\sigma}\,\hat k\times\mathbf V_t, \quad
///     \eta_1 = \frac{1+e}{2}, \; \eta_2 = \frac{(1+\beta)\kappa}{2(1+\kappa)}, \f]
/// so that V_n' = -e V_n and V_t' = -beta V_t exactly; beta from wall_tangential_restitution().
/// Angular momentum of the sphere about the contact point is conserved; the kinetic energy in
/// the wall frame changes by
/// \f$ -\tfrac m2 (1-e^2)|V_n|^2 - \tfrac m2 \tfrac{\kappa}{1+\kappa}(1-\beta^2)|\mathbf V_t|^2 \f$
/// (twice the equal-sphere loss at the same V, because the reduced mass is m, not m/2).
///
/// @param k      unit vector from the sphere centre to the wall-particle centre at contact.
/// @param v      sphere velocity (length/time). @param omega sphere spin (1/time).
/// @param v_wall wall-particle velocity, e.g. (+-V_w, 0, 0) (length/time).
/// @param e      normal restitution in [0, 1], already evaluated at V_n = k.(v - v_wall)
///               (e.g. paper Eq. 2). @param mu Coulomb friction >= 0 (0: smooth, spin kept).
/// @param beta0  sticking tangential restitution in [-1, 1].
/// @param kappa  I = kappa m sigma^2/4, > 0 (2/5 for a solid sphere).
/// @param sigma  diameter of the free sphere (length) — not the contact distance.
/// @return {dv, domega}; both zero if the contact point does not approach (k.V <= 0), since
///         an impulsive contact force can only push.
[[nodiscard]] inline WallCollisionResult wall_collision(const core::Vec3& k, const core::Vec3& v,
                                                        const core::Vec3& omega,
                                                        const core::Vec3& v_wall, double e,
                                                        double mu, double beta0, double kappa,
                                                        double sigma) noexcept {
  WallCollisionResult out;
  const core::Vec3 vc = (v - v_wall) - (0.5 * sigma) * k.cross(omega);
  const double vn = k.dot(vc);
  if (!(vn > 0.0)) return out;
  const core::Vec3 vt = vc - vn * k;
  const double beta = wall_tangential_restitution(e, mu, beta0, kappa, vn, vt.norm());
  const double two_eta1 = 1.0 + e;
  const double two_eta2 = (1.0 + beta) * kappa / (1.0 + kappa);
  out.dv = -(two_eta1 * vn) * k - two_eta2 * vt;
  out.domega = (-2.0 * two_eta2 / (kappa * sigma)) * k.cross(vt);
  return out;
}

}  // namespace granular::edmd
