#pragma once
/// @file drift_diffusion.hpp
/// The seed's drift-diffusion equation (Eq. 25) for the gradient direction of a bounded (or
/// periodic) flow, for fields that do not vary along the flow (the advection term
/// -V*(z) d rho/dx* then vanishes):
///   d rho/dt* = d/dz* [ D* d rho/dz* + rho D_T* d ln T*/dz* + B* d(rho U*)/dz* ]
/// (fluxes: Eq. 21 thermal diffusion, Eq. 22 stress-induced drift, Eq. 23 Fick; Eq. 24 the sum).
/// z* = z/sigma, t* = gamma_dot t, D* = D/(sigma^2 gamma_dot), B* = B gamma_dot, U* = U/(sigma
/// gamma_dot)^2, with one reference shear rate gamma_dot for all profiles. rho is a number density
/// (any unit).
///
/// Method of lines: conservative finite volumes on uniform cells (second order; face coefficients
/// D*, D_T*, B* at the faces, T* and U* at the centres, mean density on the face for the thermal
/// term), integrated with SUNDIALS CVODE (BDF, banded or dense direct solver). The total amount
/// sum(rho) h is conserved to round-off by construction.
#include <functional>
#include <vector>

namespace granular::theory {

enum class DriftDiffusionBoundary {
  no_flux_walls,  ///< zero total flux at z_min and z_max (bounded shear cell)
  periodic,       ///< period z_max - z_min (Lees-Edwards box)
};

using Profile = std::function<double(double z_star)>;

struct DriftDiffusionProfiles {
  Profile temperature;        ///< T*(z) > 0 (required)
  Profile diffusion;          ///< D*(z) > 0 (required)
  Profile mobility;           ///< B*(z) >= 0; empty = 0 (no stress-induced drift)
  Profile potential;          ///< U*(z); empty = 0
  Profile thermal_diffusion;  ///< D_T*(z); empty = D*(z) (the 13-moment result, MIXTURE_NOTE.md)
};

struct DriftDiffusionProblem {
  double z_min = -0.5;  ///< sigma units
  double z_max = 0.5;
  int cells = 200;
  DriftDiffusionBoundary boundary = DriftDiffusionBoundary::no_flux_walls;
  DriftDiffusionProfiles profiles;
  Profile initial_density;           ///< rho(z, 0) >= 0, averaged over each cell (4-point Gauss)
  std::vector<double> output_times;  ///< t* >= 0, strictly increasing
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-12;  ///< in density units
};

struct DriftDiffusionSolution {
  std::vector<double> z;                     ///< cell centres
  std::vector<double> times;                 ///< = output_times
  std::vector<std::vector<double>> density;  ///< density[k][i] at times[k], cell i
  std::vector<double> amount;                ///< sum_i rho_i h at each output time
  long steps = 0;                            ///< CVODE steps
  long rhs_evaluations = 0;
};

/// Solves the problem. Throws std::invalid_argument for bad input (missing or non-positive
/// profiles, D* + B* U* <= 0 somewhere — backward diffusion, ill-posed — or a grid too coarse for
/// the drift: the face weights of the scheme must stay positive, which bounds the cell Peclet
/// number) and std::runtime_error if CVODE fails.
DriftDiffusionSolution solve_drift_diffusion(const DriftDiffusionProblem& problem);

/// The exact zero-flux steady state of the discrete scheme (no-flux walls only), scaled to the
/// given total amount sum rho_i h. The continuum limit is
///   rho(z) ∝ exp(-∫ [D_T* (ln T*)' + B* U*'] /(D* + B* U*) dz).
std::vector<double> drift_diffusion_discrete_steady_state(const DriftDiffusionProblem& problem,
                                                          double total_amount);

}  // namespace granular::theory
