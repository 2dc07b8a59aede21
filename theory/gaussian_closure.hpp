#pragma once
/// @file gaussian_closure.hpp
/// Anisotropic Gaussian ("generalized Maxwellian", lowest GME of Lutsko 2004) closure of the Enskog
/// second-moment equations for steady unbounded simple shear of smooth inelastic spheres
/// (THEORY.md §1.5). The velocity distribution is a Gaussian with covariance theta_ij (the kinetic
/// second moment); the Enskog collision integrals, including the sigma-shift of the neighbour's
/// mean velocity, are evaluated by product Gauss quadrature over the collision direction, and the
/// four steady balances are solved by a damped Newton iteration (Eigen) with a convergence check.
///
/// Axes: x flow, y gradient, z vorticity. The seed (Zamankhan et al. 2002) uses z for the gradient:
/// the seed's T*_z is `temperature.yy` here and its T*_y is `temperature.zz`.
#include "theory/radial_distribution.hpp"

namespace granular::theory {

/// Symmetric tensor of simple shear: only xx, yy, zz and xy = yx are nonzero (xz = yz = 0 by the
/// reflection symmetry z -> -z of simple shear).
struct ShearTensor {
  double xx = 0.0;  ///< flow-flow
  double yy = 0.0;  ///< gradient-gradient
  double zz = 0.0;  ///< vorticity-vorticity
  double xy = 0.0;  ///< flow-gradient (shear)
  [[nodiscard]] double trace() const { return xx + yy + zz; }
};

/// Quadrature and solver settings. The integrands are analytic on the sphere; 24 x 48 nodes give
/// T* to ~1e-10 relative over 0.01 <= phi <= 0.55, 0.5 <= e <= 0.93 (tests compare with 48 x 96).
struct GaussianClosureOptions {
  int polar_nodes = 24;      ///< Gauss-Legendre nodes in cos(theta) on [-1, 1] (even)
  int azimuthal_nodes = 48;  ///< equispaced nodes in the azimuth on [0, 2 pi) (even)
  double tolerance = 1e-12;  ///< Newton tolerance on the scaled residual and step
  int max_iterations = 60;
};

/// Enskog collision moments for a Gaussian pair, per unit n1 n2 sigma^2 chi m:
///   C_ij = n1 n2 sigma^2 chi m I_ij,   I_ij = ∮ dk { -beta (M3 - mu M2)(k_i d_j + k_j d_i) +
///   beta^2 M3 k_i k_j }, P^c_ij (pair part) = (1+e) m sigma^3 chi n1 n2 /4 · J_ij,   J_ij = ∮ dk
///   M2 k_i k_j,
/// with beta = (1+e)/2, relative velocity g = V1 - V2 + s, s = -shift k_y e_x (shift = gamma_dot
/// sigma), g.k ~ N(mu = k.s, v = k.(theta1 + theta2).k), d = theta1 k / v and
/// M_j = E[Theta(g.k)(g.k)^j] (truncated-Gaussian moments). C_ij is the collisional rate of change
/// of sum m V1_i V1_j of species 1 (THEORY.md §1.5, generalised to two covariances for mixtures).
/// Units: theta in velocity^2, shift in velocity; I in velocity^3, J in velocity^2.
struct GaussianCollisionMoments {
  ShearTensor source;           ///< I_ij
  ShearTensor stress_transfer;  ///< J_ij
};

/// Evaluates I_ij and J_ij. Requires positive-definite theta1, theta2, 0 < e <= 1, shift >= 0.
GaussianCollisionMoments gaussian_collision_moments(double e, const ShearTensor& theta1,
                                                    const ShearTensor& theta2, double shift,
                                                    const GaussianClosureOptions& options = {});

/// Steady simple-shear solution of the Gaussian closure (reduced by sigma and gamma_dot).
struct GaussianClosureResult {
  double t_star = 0.0;             ///< T* = tr(theta)/3/(sigma gamma_dot)^2
  ShearTensor temperature;         ///< theta_ij/(sigma gamma_dot)^2 (kinetic second moment)
  ShearTensor kinetic_stress;      ///< P^k*_ij = phi theta*_ij
  ShearTensor collisional_stress;  ///< P^c*_ij
  ShearTensor stress;              ///< P*_ij = P/(rho_p sigma^2 gamma_dot^2); stress.xy < 0
  double pressure = 0.0;           ///< p* = tr P*/3
  double normal_stress_difference_1 = 0.0;  ///< N1* = P*_xx - P*_yy
  double normal_stress_difference_2 = 0.0;  ///< N2* = P*_yy - P*_zz
  double friction = 0.0;                    ///< mu = -P_xy/p
  double reduced_shear_rate = 0.0;          ///< a = gamma_dot sigma/sqrt(theta) = 1/sqrt(T*)
  int iterations = 0;                       ///< Newton iterations used
  double residual = 0.0;                    ///< final scaled residual ||F||_inf
};

/// Solves the steady balances of the kinetic second moment in simple shear u = gamma_dot y e_x,
///   C_xx = 2 gamma_dot P^k_xy,  C_yy = 0,  C_zz = 0,  C_xy = gamma_dot P^k_yy,
/// for theta_xx, theta_yy, theta_zz, theta_xy (THEORY.md §1.5; method: Lutsko, PRE 70, 061101
/// (2004) Sec. II; numbers and implementation ours). Valid 0 < phi < 1, 0 < e < 1, chi > 0
/// (Enskog level: reliable for phi <~ 0.5; dense states deviate from MD, THEORY.md §2).
/// Throws std::invalid_argument for bad input and std::runtime_error if Newton does not converge.
GaussianClosureResult gaussian_closure_simple_shear(double phi, double e, double chi,
                                                    const GaussianClosureOptions& options = {});
GaussianClosureResult gaussian_closure_simple_shear(double phi, double e,
                                                    const RadialDistribution& closure,
                                                    const GaussianClosureOptions& options = {});

}  // namespace granular::theory
