#pragma once
/// @file references.hpp
/// Theory references of validation cases: what kinetic theory predicts for a case's scene.
/// This is the place where sim/ scenes meet theory/ functions (compare/ only).
///
/// Reduced units throughout: sigma = m = 1, time 1/gamma_dot, so temperatures are T*, diffusion
/// coefficients D*, times t*. Axes follow the paper (x flow, y vorticity, z gradient); theory/
/// uses y for the gradient, so the paper's T_z* is theory's `temperature.yy`.
///
/// Restitution. theory/ is written for a constant coefficient e. For the paper's impact-velocity
/// law e(V_n) = 1 - (1 - e0)(V_n/V0)^(1/5) the references use an effective constant e_eff that
/// dissipates the same energy (effective_restitution below), evaluated self-consistently at the
/// predicted temperature (theory curves) or at the measured temperature (formulas that take a
/// measured T*). Argument restitution = "e0" uses e0 itself instead (what a reader of the paper
/// might assume).
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "compare/validation/case_file.hpp"
#include "compare/validation/tolerance.hpp"
#include "sim/core/scene.hpp"

namespace granular::compare::validation {

/// Effective constant restitution of the impact-velocity law for a sheared Gaussian gas:
/// \f[ 1 - e_{eff}^2 = \frac{\oint dk \int_0^\infty du\, u^3 [1 - e(u)^2]\, N(u; \mu_k, 2T)}
///                          {\oint dk \int_0^\infty du\, u^3 N(u; \mu_k, 2T)} \f]
/// where u = k.(v_i - v_j) is the normal approach speed of a colliding pair (collision rate
/// proportional to u, energy lost per collision (m/4)(1 - e^2)u^2), the relative velocity is
/// Gaussian with variance 2T per component about the mean shear difference -gamma_dot sigma k_z
/// e_x across the contact, so mu_k = -k_x k_z (reduced units), and
/// e(u) = clamp(1 - (1 - e0)(u/V0*)^(1/5), 0, 1) is the paper's Eq. 2.
/// Source: derived here (energy balance of the Enskog collision operator for a Gaussian
/// distribution, as in THEORY.md §1.5 with a speed-dependent e); not from the paper.
/// @param e0 restitution at V_n = V0 (0 < e0 <= 1)
/// @param v0_star V0/(sigma gamma_dot) (> 0)
/// @param t_star isotropic temperature T* = theta/(sigma gamma_dot)^2 (> 0)
/// @return e_eff in [0, 1]. Validity: the Gaussian (isotropic) approximation of the velocity
///   distribution; anisotropy of a few % (THEORY.md §1.5 table) changes e_eff by much less.
double effective_restitution(double e0, double v0_star, double t_star);

/// Lookup of values measured in the same run (nullopt when that observable is not available).
using MeasuredLookup = std::function<std::optional<Measured>(const std::string& observable)>;

struct TheoryEvaluation {
  ReferenceValue value;
  std::string note;  ///< e.g. "e_eff = 0.9612 at T* = 4.38; g0 = seed (phi_m 0.65)"
};

/// Names of the theory functions a case may reference:
///  T_star_lsjc, T_star_gd99, T_star_gaussian_closure   args: g0, packing_limit, restitution,
///                                                       component (GC only: trace | flow |
///                                                       vorticity | gradient)
///  P_star_xz_gaussian_closure, pressure_star_gaussian_closure   args: g0, restitution
///  D_star_z_seed     D*_z = sqrt(pi) T_z*^(1/2)/[8(1+e) phi g0]   args: g0, temperature
///  D_star_z_grad     D*_z = sqrt(pi) T_z*/[8(1+e) phi g0 sqrt(T*)] args: g0, temperature
///  mean_free_time_enskog   tau* = 1/omega_E, omega_E = (24/sqrt(pi)) phi g0 sqrt(T*)
///                                                       args: g0, temperature
///  half_vorticity    omega_y* = 1/2 (rigid rotation with the mean flow: <omega> = curl(u)/2)
///  Q6_sqrtNb_uncorrelated   E[Q6 sqrt(N_b)] = sqrt(2/13) Gamma(7)/Gamma(13/2) for random bonds
/// Common args: g0 = seed | carnahan-starling | torquato | ... (theory/radial_distribution.hpp),
/// temperature = measured (T* and T_z* of this run) | gaussian_closure (predicted, with the same
/// g0), restitution = effective | e0.
const std::vector<std::string>& theory_function_names();

/// Evaluates a theory reference for a scene. Throws std::invalid_argument for unknown functions
/// or arguments and std::runtime_error when a needed measured value is missing.
TheoryEvaluation evaluate_theory(const TheoryReference& reference, const core::Scene& scene,
                                 const MeasuredLookup& measured);

/// The scene's restitution, for theory: constant e, or the impact-velocity law in reduced units.
struct RestitutionLaw {
  bool velocity_dependent = false;
  double e0 = 1.0;       ///< constant e, or e0 of the law
  double v0_star = 0.0;  ///< V0/(sigma gamma_dot)
};
RestitutionLaw restitution_law(const core::Scene& scene);

/// Restitution theory should use at temperature t_star ("effective" or "e0" mode).
double theory_restitution(const RestitutionLaw& law, double t_star, bool use_e0 = false);

/// Steady T* of a theory ("lsjc" | "gd99" | "gaussian_closure") for a restitution law, solved
/// self-consistently with e = theory_restitution(law, T*). For the Gaussian closure the result
/// also carries the gradient component (T_z* in paper axes), the shear stress and the pressure.
struct ShearPrediction {
  double t_star = 0.0;
  double t_gradient = 0.0;  ///< paper T_z*
  double t_vorticity = 0.0; ///< paper T_y*
  double t_flow = 0.0;
  double p_xz = 0.0;        ///< P*_xz (negative), Gaussian closure only (NaN otherwise)
  double pressure = 0.0;    ///< p* (Gaussian closure; LSJC/GD99 NS pressure otherwise)
  double e_used = 0.0;
  double g0 = 0.0;
};
ShearPrediction predict_shear(const std::string& theory, double phi, const RestitutionLaw& law,
                              const std::string& g0_name, double packing_limit, bool use_e0 = false);

}  // namespace granular::compare::validation
