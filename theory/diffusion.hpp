#pragma once
/// @file diffusion.hpp
/// Self-diffusion of smooth inelastic hard spheres (first-Sonine Enskog tracer theory,
/// THEORY.md §1.6). Two reductions are used:
///  - "hat" values D/(sigma sqrt(theta)) (no shear rate needed: homogeneous states), and
///  - shear-reduced values D* = D/(sigma^2 gamma_dot) = hat value x sqrt(T*), T* = theta/(sigma
///  gamma_dot)^2.
/// All functions require 0 < phi < 1, chi = g0(phi) > 0 and (where it appears) 0 < e <= 1.
namespace granular::theory {

/// Steady-state (no net cooling) tracer diffusivity, D = theta/nu_D with
/// nu_D = (4/3)(1+e) sqrt(pi) n sigma^2 chi sqrt(theta):
///   D/(sigma sqrt(theta)) = sqrt(pi)/(8 (1+e) phi chi).
/// This is the seed's expression (Zamankhan et al. 2002, text after Eq. 16 and Fig. 5c).
double self_diffusion_steady_reduced(double phi, double e, double chi);

/// The seed's steady-shear form D* = sqrt(pi) T*^(1/2)/[8 (1+e) phi chi]
/// (Zamankhan et al. 2002, after Eq. 16). T* > 0.
double self_diffusion_shear(double phi, double e, double chi, double t_star);

/// The seed's lateral (gradient-direction) value: the same formula with the gradient temperature
/// T*_z (seed axes; `temperature.yy` of the Gaussian closure) under the root:
///   D*_z = sqrt(pi) T_z*^(1/2)/[8 (1+e) phi chi].
double self_diffusion_lateral_seed(double phi, double e, double chi, double t_gradient_star);

/// Anisotropic Grad tracer result for the gradient direction in simple shear (THEORY.md §1.6):
///   D*_yy = theta_yy/nu_D  =>  D*_yy = sqrt(pi) T*_yy/(8 (1+e) phi chi sqrt(T*)),
/// T* = trace/3, T*_yy = gradient component. Differs from the seed's lateral form by
/// sqrt(T_yy/T) (<= 1% for phi >= 0.3 in the §1.5 table).
double self_diffusion_gradient_grad(double phi, double e, double chi, double t_star,
                                    double t_gradient_star);

/// Homogeneous cooling state (Enskog-Lorentz Chapman-Enskog, D = theta/(nu_D - zeta/2)):
///   D_HCS/(sigma sqrt(theta)) = sqrt(pi)/(4 (1+e)^2 phi chi) = steady value x 2/(1+e)
/// (structure as Dufty, Brey & Lutsko, PRE 65, 051303 (2002), Eq. 103).
double self_diffusion_hcs_reduced(double phi, double e, double chi);

/// Elastic Chapman-Enskog (first Sonine) value D = 3/(8 n sigma^2 chi) sqrt(theta/pi):
///   D/(sigma sqrt(theta)) = sqrt(pi)/(16 phi chi). Higher Sonine orders add about +2%.
double self_diffusion_chapman_enskog_reduced(double phi, double chi);

/// Dilute (Boltzmann, chi = 1) elastic value D/(sigma sqrt(theta)) = sqrt(pi)/(16 phi).
double self_diffusion_dilute_reduced(double phi);

}  // namespace granular::theory
