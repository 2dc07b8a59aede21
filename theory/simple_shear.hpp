#pragma once
/// @file simple_shear.hpp
/// Steady unbounded simple shear of smooth inelastic spheres at Navier-Stokes order:
/// Lun, Savage, Jeffrey & Chepurniy (1984) and Garzo & Dufty (1999).
///
/// Reduced variables (THEORY.md §0): T* = theta/(sigma gamma_dot)^2 with theta = <C^2>/3 the
/// granular temperature in velocity^2 units; P* = P/(rho_p sigma^2 gamma_dot^2) with rho_p the
/// material density; phi the solid fraction; e the normal restitution; chi = g0(phi) the pair
/// distribution at contact. Axes: x flow, y gradient, z vorticity (the seed's z is our y).
#include "theory/radial_distribution.hpp"

namespace granular::theory {

/// LSJC's dimensionless functions f1..f5 (THEORY.md §1.2; LSJC 1984, Eqs. 4.1-4.6 as written in
/// MFIX `gt_pde_lun`): p = rho_p theta f1, mu = rho_p sigma sqrt(theta) f2,
/// lambda = rho_p sigma sqrt(theta) f3, k = rho_p sigma sqrt(theta) f4, Gamma = rho_p theta^1.5
/// f5/sigma.
///   f1 = phi[1 + 2(1+e)phi chi]
///   f2 = (5 sqrt(pi)/96)[(1 + (8/5)eta phi chi)(1 + (8/5)eta(3eta-2)phi chi)/(eta(2-eta)chi)
///        + (768/(25 pi)) eta phi^2 chi],  eta = (1+e)/2
///   f3 = (8/(3 sqrt(pi))) eta phi^2 chi
///   f4 = (25 sqrt(pi)/(16 eta(41-33eta)chi))[(1 + (12/5)eta phi chi)(1 + (12/5)eta^2(4eta-3)phi
///   chi)
///        + (64/(25 pi))(41-33eta)(eta phi chi)^2]
///   f5 = (12/sqrt(pi))(1 - e^2) phi^2 chi
struct LsjcCoefficients {
  double f1 = 0.0;  ///< pressure
  double f2 = 0.0;  ///< shear viscosity
  double f3 = 0.0;  ///< bulk viscosity
  double f4 = 0.0;  ///< pseudo-thermal conductivity
  double f5 = 0.0;  ///< collisional dissipation
};

/// LSJC f1..f5. Valid 0 < phi < 1, 0 < e <= 1, chi > 0 (a dense-gas theory: use phi < ~0.55).
LsjcCoefficients lsjc_coefficients(double phi, double e, double chi);

/// Steady simple-shear state predicted by a Navier-Stokes-order theory (isotropic temperature).
struct SimpleShearState {
  double t_star = 0.0;        ///< T* = theta/(sigma gamma_dot)^2
  double pressure = 0.0;      ///< p* = p/(rho_p sigma^2 gamma_dot^2)
  double shear_stress = 0.0;  ///< -P*_xy (positive)
  double friction = 0.0;      ///< mu = -P_xy/p
};

/// LSJC steady unbounded simple shear (shear work mu gamma_dot^2 = dissipation Gamma), THEORY.md
/// §1.2:
///   T* = f2/f5 = 5 pi/[1152 (1-e^2) phi^2 chi] { 4[1 + (4/5)(1+e)phi chi][1 + (2/5)(1+e)(3e-1)phi
///   chi]
///        /[(1+e)(3-e)chi] + (384/(25 pi))(1+e) phi^2 chi },
///   p* = f1 f2/f5,  -P*_xy = f2^(3/2)/f5^(1/2),  mu = (f2 f5)^(1/2)/f1.
/// Stand-in for the seed's Eq. 15 (same 13-moment structure; its exact grouping is illegible).
/// Valid 0 < phi < 1, 0 < e < 1 (e = 1 has no steady state), chi > 0.
SimpleShearState lsjc_simple_shear(double phi, double e, double chi);
/// Same, with chi = g0(closure, phi) (the closure's phi range applies).
SimpleShearState lsjc_simple_shear(double phi, double e, const RadialDistribution& closure);

/// T*_LSJC alone (see lsjc_simple_shear).
double lsjc_temperature(double phi, double e, double chi);
double lsjc_temperature(double phi, double e, const RadialDistribution& closure);

/// Garzo & Dufty (1999) revised-Enskog Navier-Stokes coefficients, first Sonine approximation
/// around the homogeneous cooling state, as implemented in MFIX `gt_pde_gd` (THEORY.md §1.3).
/// All are reduced by the dilute elastic values eta0 = (5 sqrt(pi)/96) rho_p sigma sqrt(theta) and
/// nu0 = n m theta/eta0 = (96/(5 sqrt(pi))) phi sqrt(theta)/sigma.
///   c*    = 32(1-e)(1-2e^2)/(81 - 17e + 30e^2(1-e))      (= 2 a2, HCS fourth cumulant)
///   zeta* = (5/12) chi (1-e^2)(1 + 3c*/32)                 (cooling rate / nu0)
///   nu_eta* = chi(1+e)(3-e)/4 (1 - c*/64)
///   gamma* = (128/(5 pi)) phi^2 chi (1+e)(1 - c*/32)        (bulk viscosity / eta0)
///   eta_k* = [1 - (2/5)(1+e)(1-3e)phi chi]/(nu_eta* - zeta*/2)
///   eta*  = eta_k*[1 + (4/5)phi chi(1+e)] + (3/5)gamma*     (shear viscosity / eta0)
///   p*    = 1 + 2(1+e)phi chi                                (p = n m theta p*)
struct Gd99Coefficients {
  double c_star = 0.0;
  double zeta_star = 0.0;
  double nu_eta_star = 0.0;
  double gamma_star = 0.0;
  double eta_kinetic_star = 0.0;
  double eta_star = 0.0;
  double pressure_factor = 0.0;  ///< p* = p/(n m theta)
};

/// GD99 coefficients. Valid 0 < phi < 1, 0 < e <= 1, chi > 0; throws if eta* <= 0 (strongly
/// inelastic dense states where the first-Sonine kinetic viscosity changes sign).
Gd99Coefficients gd99_coefficients(double phi, double e, double chi);

/// NS-order steady simple shear with GD99 coefficients (eta gamma_dot^2 = (3/2) n m theta zeta):
///   T*_GD99 = 5 pi eta*/[1152 (1-e^2) phi^2 chi (1 + 3c*/32)],
///   p* = phi T* p*_GD,  -P*_xy = (5 sqrt(pi)/96) eta* sqrt(T*).
/// Valid 0 < phi < 1, 0 < e < 1, chi > 0. NS order is not exact for steady shear (the reduced
/// shear rate is fixed by e, THEORY.md §1.3 note); the Gaussian closure is the better reference.
SimpleShearState gd99_simple_shear(double phi, double e, double chi);
SimpleShearState gd99_simple_shear(double phi, double e, const RadialDistribution& closure);
double gd99_temperature(double phi, double e, double chi);
double gd99_temperature(double phi, double e, const RadialDistribution& closure);

}  // namespace granular::theory
