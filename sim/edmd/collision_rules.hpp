#pragma once
/// @file collision_rules.hpp
/// Instantaneous binary collision rules for equal inelastic spheres (pure functions, reduced
/// units sigma = m = 1 unless stated). Paper Eqs. 1-7 (Zamankhan et al., PRE 66, 021303, 2002),
/// after Walton (1993) and Lun & Bent (1994).
#include <algorithm>
#include <cmath>

#include "sim/core/vec.hpp"

namespace granular::edmd {

using core::Vec3;

/// Constant normal restitution e.
struct ConstantE {
  double e = 1.0;
  [[nodiscard]] double operator()(double /*vn*/) const { return e; }
};

/// Impact-velocity dependent restitution, paper Eq. 2:
/// \f[ e(V_n) = 1 - (1 - e_0) (V_n / V_0)^{1/5}, \f]
/// clamped to [0, 1]. @param v0 reference speed in the engine's velocity unit (sigma/t_u).
/// e(V0) = e0; e -> 1 as Vn -> 0; e would become negative for Vn > V0 (1-e0)^-5, hence the clamp.
struct ImpactVelocityE {
  double e0 = 1.0;
  double v0 = 1.0;
  [[nodiscard]] double operator()(double vn) const {
    const double e = 1.0 - (1.0 - e0) * std::pow(vn / v0, 0.2);
    return std::clamp(e, 0.0, 1.0);
  }
};

/// Velocity changes of a binary collision.
struct PairImpulse {
  Vec3 dv_i = Vec3::Zero();   ///< v_i' - v_i
  Vec3 dv_j = Vec3::Zero();   ///< v_j' - v_j  (= -dv_i: momentum conserved exactly)
  Vec3 dw = Vec3::Zero();     ///< omega' - omega, the same for i and j (Eq. 7)
  double vn = 0.0;            ///< |k . V| before impact
  double e = 1.0;             ///< restitution used
  double beta = -1.0;         ///< tangential restitution used
};

/// Smooth inelastic spheres: only the normal relative velocity changes,
/// (k . V') = -e (k . V), with J/m = (1+e)/2 (k . g) k (Eqs. 1, 5 with eta2 = 0).
/// @param k unit vector from i to j at contact; @param g = v_i - v_j; @param e restitution.
[[nodiscard]] inline PairImpulse smooth_collision(const Vec3& k, const Vec3& g, double e) {
  PairImpulse r;
  const double gn = k.dot(g);  // > 0 when approaching
  r.vn = gn;
  r.e = e;
  const Vec3 j = (0.5 * (1.0 + e) * gn) * k;  // J/m, impulse on j is +J
  r.dv_i = -j;
  r.dv_j = j;
  return r;
}

/// Rough inelastic spheres (Walton 1993; Lun & Bent 1994; paper Eqs. 3-7):
/// contact-point velocity \f$ V = g - (\sigma/2) k \times (\omega_i + \omega_j) \f$,
/// \f$ \beta = \min(\beta_0, -1 + \mu (1+e)(1+1/\kappa) |V_n|/|V_t|) \f$,
/// \f$ J/m = \eta_1 V_n + \eta_2 V_t \f$, \f$ \eta_1 = (1+e)/2 \f$,
/// \f$ \eta_2 = (1+\beta)\kappa/(2(1+\kappa)) \f$, \f$ \Delta\omega = -(2\eta_2/(\kappa\sigma)) k \times V_t \f$.
/// Conserves linear momentum exactly and angular momentum about the contact point; kinetic
/// energy for e = 1 and beta = +-1. @param sigma diameter (reduced: 1); @param kappa = 4I/(m sigma^2).
[[nodiscard]] inline PairImpulse rough_collision(const Vec3& k, const Vec3& g, const Vec3& w_i,
                                                 const Vec3& w_j, double e, double mu,
                                                 double beta0, double kappa, double sigma) {
  PairImpulse r;
  const Vec3 vc = g - (0.5 * sigma) * k.cross(w_i + w_j);
  const double gn = k.dot(vc);
  const Vec3 vt = vc - gn * k;
  const double vt_norm = vt.norm();
  double beta = beta0;
  if (vt_norm > 0.0) {
    const double sliding = -1.0 + mu * (1.0 + e) * (1.0 + 1.0 / kappa) * gn / vt_norm;
    beta = std::min(beta0, sliding);
  }
  const double eta1 = 0.5 * (1.0 + e);
  const double eta2 = (1.0 + beta) * kappa / (2.0 * (1.0 + kappa));
  const Vec3 j = (eta1 * gn) * k + eta2 * vt;
  r.dv_i = -j;
  r.dv_j = j;
  r.dw = (-2.0 * eta2 / (kappa * sigma)) * k.cross(vt);
  r.vn = gn;
  r.e = e;
  r.beta = beta;
  return r;
}

}  // namespace granular::edmd
