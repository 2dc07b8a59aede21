#pragma once
/// @file mixture.hpp
/// Binary mixture of differently coloured, mechanically identical smooth spheres (the seed's
/// Appendix, Eqs. A1-A17): 13-moment (Grad) / revised-Enskog transport of one colour along the
/// gradient direction of a shear flow. The seed's closed forms A16-A17 are badly garbled in the
/// OCR; the expressions below are re-derived in theory/MIXTURE_NOTE.md, which lists what was
/// legible, what was ambiguous and which reading was taken.
///
/// Species-l flux along the gradient (seed Eq. 24, our reconstruction):
///   rho u* = -[ D* d rho/dz* + rho D_T* d ln T*/dz* + B* d(rho U*)/dz* ]
/// Reduced units: z* = z/sigma, D* = D/(sigma^2 gamma_dot), B* = B gamma_dot,
/// U* = U/(sigma gamma_dot)^2, T* = theta/(sigma gamma_dot)^2.
namespace granular::theory {

/// Linearised Grad collision moment of species l with species m (equal masses and diameters):
///   C^{lm}_ij = -(2/5)(1+e) chi sigma^2 sqrt(pi theta) [ self(e) n^m Pi^l_ij + cross(e) n^l
///   Pi^m_ij ], self = 10/3 + (3 - e) = (19 - 3e)/3,   cross = (3 - e) - 10/3 = -(1 + 3e)/3,
/// with Pi^l the traceless kinetic stress of species l (MIXTURE_NOTE.md §2; the seed's A15 has the
/// same structure {c + (5/2)[2 + (1-e0)]} a^l + {(5/2)[2 + (1-e0)] - c} a^p with an illegible c).
/// self + cross = 2(3 - e) recovers the one-component nu_eta = nu0 chi (1+e)(3-e)/4.
/// Valid 0 < e <= 1.
struct GradMixtureRelaxation {
  double self = 0.0;
  double cross = 0.0;
};
GradMixtureRelaxation grad_mixture_relaxation(double e);

/// 13-moment gradient-direction deviator of the kinetic second moment in steady simple shear,
/// a_yy/theta = a_zz/theta = -(5/3)(1 - e)/(3 - e)  (linear Grad with production terms; equals
/// the dilute Lutsko 2004 result P_yy/(n T) = 2(2+e)/(3(3-e)); density independent at this order).
double grad_gradient_deviator(double e);

/// Transport coefficients of one colour in the gradient direction (MIXTURE_NOTE.md §3-4):
///   nu_D/gamma_dot = 8(1+e) phi chi sqrt(T*)/sqrt(pi)             (drag frequency, seed A12)
///   D*   = T*/(nu_D/gamma_dot) = sqrt(pi) T*^(1/2)/[8(1+e) phi chi]  (Fick, = seed D*)
///   D_T* = D* [1 + 2(1+e) phi chi]                               (kinetic + collisional pressure)
///   B*   = 1/(nu_D/gamma_dot) = sqrt(pi)/[8(1+e) phi chi T*^(1/2)]   (mobility)
///   U*   = a_zz/(sigma gamma_dot)^2 [1 + (4/5)(1+e) phi chi]
///        = -T*(1-e)[5 + 4(1+e) phi chi]/[3(3-e)]                  (potential)
/// Valid 0 < phi < 1, 0 < e <= 1, chi > 0, T* > 0 (Enskog level; phi <~ 0.5).
struct BinaryMixtureCoefficients {
  double drag_frequency = 0.0;       ///< nu_D/gamma_dot
  double self_diffusion = 0.0;       ///< D*
  double thermal_diffusion = 0.0;    ///< D_T*
  double mobility = 0.0;             ///< B*
  double potential = 0.0;            ///< U*
  double effective_diffusion = 0.0;  ///< D* + B* U*: coefficient of d rho/dz* (must be > 0)
};
BinaryMixtureCoefficients binary_mixture_coefficients(double phi, double e, double chi,
                                                      double t_star);

}  // namespace granular::theory
