#pragma once
/// @file mixing_series.hpp
/// Fickian mixing of two coloured halves along the gradient direction (seed Eqs. 16-18,
/// THEORY.md §1.8). Light particles start in the upper half, Phi* = Phi_l/Phi_s = 1 for z* > 0 and
/// 0 for z* < 0, and diffuse with dPhi*/dt* = D* sigma*^2 d^2Phi*/dz*^2, where z* = z/L_z in
/// [-1/2, 1/2], t* = gamma_dot t, D* = D_z/(sigma^2 gamma_dot) and sigma* = sigma/L_z.
namespace granular::theory {

enum class MixingGeometry {
  periodic,       ///< Lees-Edwards box, period L_z (the seed's Eq. 18, decoded)
  no_flux_walls,  ///< bounded box, dPhi*/dz* = 0 at z* = +-1/2 (seed Sec. IV)
};

/// A truncated series: never a bare double.
struct SeriesValue {
  double value = 0.0;        ///< partial sum
  double error_bound = 0.0;  ///< rigorous bound on the truncation error |value - limit|
                             ///< (floating-point rounding, ~1e-16 x terms, is not included)
  int terms = 0;             ///< number of nonzero terms summed
};

/// Light-particle fraction Phi*(z*, t*):
///   periodic:      Phi* = 1/2 + sum_{n odd} (2/(n pi)) sin(2 n pi z*) exp(-4 pi^2 n^2 sigma*^2 D*
///   t*) no-flux walls: Phi* = 1/2 + sum_{n odd} (2/(n pi)) sin(n pi z*) exp(-pi^2 n^2 sigma*^2 D*
///   t*)
/// Terms are added until the tail bound (2/(N pi)) exp(-a N^2)/(1 - exp(-4 a N)), N the next odd
/// index and a the decay constant, is <= tolerance. At t* = 0 the exact step is returned
/// (1, 0, or 1/2 on an interface) with zero error. Requires -1/2 <= z* <= 1/2, t* >= 0, D* > 0,
/// 0 < sigma* < 1, tolerance > 0; throws std::runtime_error if max_terms is not enough
/// (t* extremely small: use a larger tolerance).
SeriesValue fickian_mixing_fraction(MixingGeometry geometry, double z_star, double t_star,
                                    double d_star, double sigma_star, double tolerance = 1e-12,
                                    int max_terms = 10'000'000);

/// Decay rate (per unit t*) of the slowest mode, used to fit D* from measured profiles:
/// 4 pi^2 sigma*^2 D* (periodic, mode sin(2 pi z*)) or pi^2 sigma*^2 D* (walls, mode sin(pi z*)).
double mixing_slowest_mode_rate(MixingGeometry geometry, double d_star, double sigma_star);

}  // namespace granular::theory
