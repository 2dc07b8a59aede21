#pragma once
/// @file cooling.hpp
/// Homogeneous cooling state (HCS) of smooth inelastic hard spheres: Enskog cooling rate and
/// Haff's law (THEORY.md §1.7). SI units: theta = T/m in m^2/s^2 (velocity^2), sigma in m, t in s.
namespace granular::theory {

/// HCS fourth cumulant (Sonine coefficient) a2 in the first Sonine approximation
/// (van Noije & Ernst 1998; = c*/2 of Garzo & Dufty 1999):
///   a2 = 16(1-e)(1-2e^2)/(81 - 17e + 30e^2(1-e)).  Valid 0 < e <= 1 (a2 = 0 at e = 1,
/// sign change at e = 1/sqrt(2)).
double hcs_sonine_a2(double e);

/// Enskog cooling rate zeta (1/s), dtheta/dt = -zeta theta:
///   zeta = (4/3) sqrt(pi)(1-e^2) n sigma^2 chi sqrt(theta)(1 + 3a2/16)
///        = (8/sqrt(pi))(1-e^2) phi chi sqrt(theta)/sigma (1 + 3a2/16)
/// (Garzo & Dufty 1999 as in MFIX `gt_pde_gd`; LSJC's Gamma/((3/2) n m theta) when a2 = 0).
/// `sonine_correction` = false drops the a2 factor (Maxwellian value).
/// Valid 0 < phi < 1, 0 < e <= 1, chi > 0, theta > 0, sigma > 0.
double enskog_cooling_rate(double phi, double e, double chi, double theta, double sigma,
                           bool sonine_correction = true);

/// Enskog collision frequency per particle omega_E = 4 sqrt(pi) n sigma^2 chi sqrt(theta)
/// = (24/sqrt(pi)) phi chi sqrt(theta)/sigma (1/s), Maxwellian (no a2 correction).
double enskog_collision_frequency(double phi, double chi, double theta, double sigma);

/// Haff's law: theta(t) = theta0/(1 + t/t0)^2 with t0 = 2/zeta(theta0) (Haff 1983), exact solution
/// of dtheta/dt = -zeta(theta) theta with zeta ∝ sqrt(theta).
struct HaffCooling {
  double temperature = 0.0;              ///< theta(t) (m^2/s^2)
  double haff_time = 0.0;                ///< t0 = 2/zeta(theta0) (s); +inf for e = 1
  double cooling_rate = 0.0;             ///< zeta(theta(t)) (1/s)
  double collisions_per_particle = 0.0;  ///< tau(t) = omega_E(theta0) t0 ln(1 + t/t0) (Maxwellian)
};

/// Haff's law evaluated at time t >= 0 (same validity as enskog_cooling_rate, theta0 > 0).
HaffCooling haff_cooling(double phi, double e, double chi, double theta0, double sigma, double t,
                         bool sonine_correction = true);

/// Temperature after tau collisions per particle (Maxwellian, collision units):
///   theta(tau) = theta0 exp(-(1-e^2) tau/3)  (THEORY.md §1.7, S4). tau >= 0.
double haff_temperature_per_collision(double e, double theta0, double tau);

}  // namespace granular::theory
