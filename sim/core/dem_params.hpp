#pragma once
/// @file dem_params.hpp
/// Soft-sphere (DEM) parameters of a Scene. Owned by the DEM engine (sim/dem); SI units.
/// Only read when Scene::engine == EngineKind::kDem. TOML keys: the field names, under [dem].
/// sim/dem/README.md documents every field; dem::validate_params() checks the ranges.
#include <string>

namespace granular::core {

struct DemParams {
  std::string normal_model = "linear";      ///< "linear" (Kelvin, Eq. 12) | "hertz" (Eq. 11)
  /// "none" | "viscous_coulomb" (Thompson-Grest, Eqs. 13-14) | "eq20" (G_t = ratio G_n, Eq. 20)
  /// | "mindlin" (Hertz-Mindlin tangential spring with Coulomb cap)
  std::string tangential_model = "none";
  std::string integrator = "verlet";        ///< "verlet" | "dopri5"
  double kn = 6.0e4;          ///< linear normal stiffness k_n [kg/s^2]
  double gamma_n = 3162.0;    ///< linear normal damping gamma_n [1/s]
  double gamma_s = 1581.0;    ///< linear tangential damping gamma_s [1/s]
  double hertz_kn = 2.24e9;   ///< Hertz K_n [Pa m^(1/2)]
  /// Hertz damping G_n(V) = a1 (V/V0)^p1 + a2 (V/V0)^p2 [kg/s], fixed per contact at the impact
  /// normal speed V (paper, 4.8 mm glass: 1.36, 3/5, 0.063, 2.8). V0 is not legible in the
  /// paper; 0.5 m/s (the V0 of its restitution fit, Eq. 2) is assumed.
  double hertz_gn_a1 = 1.36;  ///< [kg/s]
  double hertz_gn_p1 = 0.6;
  double hertz_gn_a2 = 0.063; ///< [kg/s]
  double hertz_gn_p2 = 2.8;
  double hertz_gn_v0 = 0.5;   ///< reference speed V0 [m/s]
  /// Damping of the Hertz law: "impact_velocity" (G_n(V) above, paper Eq. 11) or
  /// "restitution" (g delta^(1/4) d delta/dt with g = alpha(e) sqrt(m_eff K_n): the binary
  /// restitution is `restitution` at every impact speed; LAMMPS `damping tsuji`, LIGGGHTS)
  std::string hertz_damping = "impact_velocity";
  double restitution = 0.84;  ///< e of hertz_damping = "restitution", in (0, 1]
  double tangential_damping_ratio = 0.5;  ///< G_t / G_n for "eq20" and "mindlin" (paper: 1/2)
  double poisson_ratio = 0.22;  ///< nu, Mindlin k_t/k_n = 2(1-nu)/(2-nu) (glass ~0.22)
  double mu = 0.0;            ///< Coulomb friction coefficient
  double dt = 0.0;            ///< time step [s]; 0 = t_c / dt_fraction_of_tc
  double dt_fraction_of_tc = 100.0;  ///< automatic dt = t_c / this (paper: 100)
  double rtol = 1e-6;         ///< adaptive Dormand-Prince tolerances (dt fixed if 0)
  double atol = 0.0;          ///< absolute tolerance in reduced units (0: rtol * 1e-3)
  double skin = 0.3;          ///< Verlet skin in units of sigma
  double max_overlap = 0.05;  ///< abort with SimulationError above this overlap [sigma]
  int threads = 1;            ///< threads of the force loop (sim/dem/thread_team.hpp)
};

}  // namespace granular::core
