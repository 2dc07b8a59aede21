#pragma once
/// @file contact_model.hpp
/// Composition of a normal law and a tangential law into one pair contact model. The laws are
/// small value types (policies) chosen once per run; the force loop is a template on them, so
/// the hot path has no virtual call and no per-pair model switch. The formulas live in the
/// stateless kernels (linear_kelvin.hpp, hertz.hpp, viscous_coulomb.hpp, mindlin.hpp).
///
/// Conventions (SPEC §1-2): k is the unit vector from the centre of i to the contact partner
/// (sphere j, or the contact point on a wall); the contact-point velocity of i relative to j is
///   V = (v_i - v_j) - (sigma/2) k x (omega_i + omega_j)   (paper Eq. 3; omega_j = 0 for a wall),
/// V_n = k.V = d delta/dt, V_t = V - V_n k. The normal force F_n k acts on j (-F_n k on i), the
/// tangential force F_t acts on i (-F_t on j), and both spheres get the torque (sigma/2) k x F_t.
#include <cmath>
#include <type_traits>

#include "sim/core/vec.hpp"
#include "sim/dem/contact/hertz.hpp"
#include "sim/dem/contact/impact_damping.hpp"
#include "sim/dem/contact/linear_kelvin.hpp"
#include "sim/dem/contact/mindlin.hpp"
#include "sim/dem/contact/viscous_coulomb.hpp"

namespace granular::dem::contact {

// ---- normal laws -------------------------------------------------------------------------

/// Linear Kelvin normal law (paper Eq. 12). c = (1/2) m gamma_n with m the particle mass.
struct LinearNormal {
  double kn = 0.0;
  double c = 0.0;
  /// Damping coefficient of a new contact (constant for this law).
  [[nodiscard]] double impact_damping(double /*vn*/) const { return c; }
  [[nodiscard]] double force(double delta, double delta_dot, double g) const {
    return linear_kelvin_force(delta, delta_dot, kn, g);
  }
  /// dF_n/d delta of the elastic part (for the Mindlin spring stiffness).
  [[nodiscard]] double stiffness(double /*delta*/) const { return kn; }
  /// Normal damping coefficient dF_n/d(delta_dot) at overlap delta (tangential laws scale it).
  [[nodiscard]] double damping_coefficient(double /*delta*/, double g) const { return g; }
};

/// Damped Hertz normal law (paper Eq. 11, Table II) with G_n fixed at the impact speed.
struct HertzNormal {
  double kn = 0.0;
  PowerLawDamping damping;
  [[nodiscard]] double impact_damping(double vn) const { return damping(vn); }
  [[nodiscard]] double force(double delta, double delta_dot, double g) const {
    return hertz_force(delta, delta_dot, kn, g);
  }
  [[nodiscard]] double stiffness(double delta) const { return hertz_stiffness(delta, kn); }
  [[nodiscard]] double damping_coefficient(double /*delta*/, double g) const { return g; }
};

/// Hertz normal law with constant restitution e (hertz_restitution_force): the per-contact
/// coefficient g = alpha(e) sqrt(m_eff K_n) is the same for every contact of equal spheres
/// (m_eff = m/2 = 1/2 in reduced units; 1 against an immovable wall particle), and the damping
/// grows with delta^(1/4) during the contact.
struct HertzRestitutionNormal {
  double kn = 0.0;
  double alpha = 0.0;          ///< hertz_restitution_damping(e)
  double reduced_mass = 0.5;   ///< m_eff of the contacts (reduced units)
  [[nodiscard]] double impact_damping(double /*vn*/) const {
    return alpha * std::sqrt(reduced_mass * kn);
  }
  [[nodiscard]] double force(double delta, double delta_dot, double g) const {
    return hertz_restitution_force(delta, delta_dot, kn, g);
  }
  [[nodiscard]] double stiffness(double delta) const { return hertz_stiffness(delta, kn); }
  [[nodiscard]] double damping_coefficient(double delta, double g) const {
    return g * std::sqrt(std::sqrt(delta));
  }
};

// ---- tangential laws ---------------------------------------------------------------------

/// Smooth spheres: no tangential force, spins never change.
struct NoTangential {
  static constexpr bool kNeedsSpin = false;
  static constexpr bool kHasSpring = false;
};

/// Thompson & Grest viscous tangential force, eta = (1/2) gamma_s m, Coulomb cap (Eqs. 13-14).
struct ViscousCoulomb {
  static constexpr bool kNeedsSpin = true;
  static constexpr bool kHasSpring = false;
  double eta = 0.0;
  double mu = 0.0;
};

/// Generalised nonlinear frictional model (paper Eq. 20): eta = G_t = ratio * G_n, with G_n the
/// normal law's damping coefficient (G_n(V_n) of the paper's law, g delta^(1/4) at constant e).
struct ImpactViscousCoulomb {
  static constexpr bool kNeedsSpin = true;
  static constexpr bool kHasSpring = false;
  double ratio = 0.5;
  double mu = 0.0;
};

/// Mindlin tangential spring k_t = kt_ratio * dF_n/d delta, damping ratio * G_n, Coulomb cap.
struct MindlinSpring {
  static constexpr bool kNeedsSpin = true;
  static constexpr bool kHasSpring = true;
  double kt_ratio = mindlin_stiffness_ratio(0.22);
  double damping_ratio = 0.5;
  double mu = 0.0;
};

/// How the tangential spring is treated in one evaluation.
enum class SpringMode {
  kStep,  ///< velocity Verlet: advance the spring by dt and store it (history is updated)
  kRate,  ///< ODE stage: read the spring, return d xi/dt (history unchanged)
};

/// Forces of one contact.
struct PairForce {
  double fn = 0.0;                         ///< normal force magnitude (+ repulsive), on j along k
  core::Vec3 ft = core::Vec3::Zero();      ///< tangential force on i
  core::Vec3 xi = core::Vec3::Zero();      ///< new spring (kStep) or its rate (kRate)
};

/// A normal law plus a tangential law.
template <class Normal, class Tangential>
struct ContactModel {
  using NormalLaw = Normal;
  using TangentialLaw = Tangential;
  static constexpr bool kNeedsSpin = Tangential::kNeedsSpin;
  static constexpr bool kHasSpring = Tangential::kHasSpring;
  Normal normal;
  Tangential tangential;

  /// Forces of a contact with overlap delta > 0 along k, contact-point velocity V (i relative
  /// to j), per-contact damping g (= normal.impact_damping(V_n at first touch)) and spring xi.
  template <SpringMode M>
  [[nodiscard]] PairForce evaluate(const core::Vec3& k, double delta, const core::Vec3& v,
                                   double g, const core::Vec3& xi, double dt) const {
    PairForce out;
    const double vn = k.dot(v);
    out.fn = normal.force(delta, vn, g);
    if constexpr (std::is_same_v<Tangential, NoTangential>) {
      (void)xi;
      (void)dt;
    } else {
      const core::Vec3 vt = v - vn * k;
      if constexpr (std::is_same_v<Tangential, ViscousCoulomb>) {
        out.ft = viscous_coulomb_force(vt, tangential.eta, tangential.mu, out.fn);
      } else if constexpr (std::is_same_v<Tangential, ImpactViscousCoulomb>) {
        out.ft = viscous_coulomb_force(vt, tangential.ratio * normal.damping_coefficient(delta, g),
                                       tangential.mu, out.fn);
      } else {
        static_assert(std::is_same_v<Tangential, MindlinSpring>);
        const double kt = tangential.kt_ratio * normal.stiffness(delta);
        const double eta = tangential.damping_ratio * normal.damping_coefficient(delta, g);
        const TangentialSpring s =
            M == SpringMode::kStep
                ? mindlin_step(xi, k, vt, kt, eta, tangential.mu, out.fn, dt)
                : mindlin_rate(xi, k, vt, kt, eta, tangential.mu, out.fn);
        out.ft = s.force;
        out.xi = s.xi;
      }
    }
    return out;
  }
};

/// Contact-point velocity of sphere i relative to sphere j (paper Eq. 3).
/// @param half_sigma sigma/2 [length]
[[nodiscard]] inline core::Vec3 contact_velocity(const core::Vec3& k, const core::Vec3& dv,
                                                 const core::Vec3& omega_sum,
                                                 double half_sigma) {
  return dv - half_sigma * k.cross(omega_sum);
}

}  // namespace granular::dem::contact
