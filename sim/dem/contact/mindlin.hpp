#pragma once
/// @file mindlin.hpp
/// Tangential spring-dashpot with Coulomb cap (Cundall & Strack 1979; Mindlin 1949 stiffness),
/// the "mindlin" tangential model users of LAMMPS (pair granular, tangential mindlin) and
/// LIGGGHTS (tangential history) expect.
#include <cmath>

#include "sim/core/vec.hpp"

namespace granular::dem::contact {

/// Mindlin's tangential-to-normal stiffness ratio for two spheres of the same material:
/// \f[ k_t / k_n = 8 G^* a / (2 E^* a) = 2(1-\nu)/(2-\nu) \f] (Mindlin 1949; Johnson 1985,
/// Sec. 7.2), with k_n = dF_n/d delta the normal contact stiffness. Valid 0 <= nu < 0.5.
[[nodiscard]] constexpr double mindlin_stiffness_ratio(double poisson) {
  return 2.0 * (1.0 - poisson) / (2.0 - poisson);
}

/// Result of one tangential evaluation: force on i and the (new or rate of the) spring.
struct TangentialSpring {
  core::Vec3 force = core::Vec3::Zero();  ///< F_t on particle i (-F_t on j)
  core::Vec3 xi = core::Vec3::Zero();     ///< updated spring (step) or d xi/dt (rate)
};

/// Rotates the stored spring into the current tangent plane keeping its length (the contact
/// normal turns between steps; LAMMPS pair granular does the same).
[[nodiscard]] inline core::Vec3 project_spring(const core::Vec3& xi, const core::Vec3& n) {
  const double len2 = xi.squaredNorm();
  if (len2 == 0.0) return xi;
  core::Vec3 p = xi - xi.dot(n) * n;
  const double p2 = p.squaredNorm();
  if (p2 == 0.0) return core::Vec3::Zero();
  return p * std::sqrt(len2 / p2);
}

/// One time step of the spring (velocity Verlet). With xi' = P(xi) + V_t dt:
/// \f[ \mathbf F_t = -k_t \boldsymbol\xi' - \eta \mathbf V_t, \quad |\mathbf F_t| \le \mu F_n^+ , \f]
/// and when the cap is hit (gross sliding) the spring is reset so that the elastic part carries
/// the Coulomb force: xi = -(F_t + eta V_t)/k_t (Luding 2008, Granular Matter 10, 235, Eq. 21).
/// @param xi spring at the previous step (lab frame) [length]
/// @param n unit normal from i to j; @param vt tangential slip of i relative to j [length/time]
/// @param kt tangential stiffness [mass/time^2] (>= 0); @param eta damping [mass/time]
/// @param mu friction coefficient; @param fn normal force [force]; @param dt step [time]
[[nodiscard]] inline TangentialSpring mindlin_step(const core::Vec3& xi, const core::Vec3& n,
                                                   const core::Vec3& vt, double kt, double eta,
                                                   double mu, double fn, double dt) {
  TangentialSpring r;
  r.xi = project_spring(xi, n) + vt * dt;
  r.force = -kt * r.xi - eta * vt;
  const double cap = fn > 0.0 ? mu * fn : 0.0;
  const double f2 = r.force.squaredNorm();
  if (f2 > cap * cap) {
    r.force *= cap / std::sqrt(f2);
    r.xi = kt > 0.0 ? core::Vec3(-(r.force + eta * vt) / kt) : core::Vec3::Zero();
  }
  return r;
}

/// The same law as an ODE right-hand side (Dormand-Prince stages): the spring is only read and
/// d xi/dt = V_t; the force is capped in every stage. After each accepted step the caller
/// projects the spring back onto the Coulomb cone with mindlin_step(xi, n, vt, ..., dt = 0), so
/// a sliding spring starts every step on the cone and the stages see the capped force (freezing
/// xi while sliding instead under-estimates friction during loading, when mu F_n grows faster
/// than k_t xi).
[[nodiscard]] inline TangentialSpring mindlin_rate(const core::Vec3& xi, const core::Vec3& n,
                                                   const core::Vec3& vt, double kt, double eta,
                                                   double mu, double fn) {
  TangentialSpring r;
  const core::Vec3 xp = xi - xi.dot(n) * n;
  r.force = -kt * xp - eta * vt;
  const double cap = fn > 0.0 ? mu * fn : 0.0;
  const double f2 = r.force.squaredNorm();
  if (f2 > cap * cap) r.force *= cap / std::sqrt(f2);
  r.xi = vt;
  return r;
}

}  // namespace granular::dem::contact
