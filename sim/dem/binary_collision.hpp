#pragma once
/// @file binary_collision.hpp
/// Binary-collision harness: two equal spheres, or one sphere and a fixed plane, meeting at a
/// given normal (and optional tangential) impact speed, integrated with the DEM contact laws and
/// integrators of the engine (velocity Verlet or Dormand-Prince 5(4)). Reports the contact time,
/// the peak normal force, the normal and tangential restitution and the force-time curve.
/// It backs `granular contact` and the contact-law tests; all inputs and outputs are SI.
///
/// Internally it works in reduced units (length sigma, mass m, time sigma/V_n). The contact
/// starts at t = 0 with zero overlap; its end is located between two steps by the root of the
/// cubic Hermite interpolant of delta(t) (which uses delta and d delta/dt at both ends).
#include <cstdint>
#include <functional>
#include <vector>

#include "sim/core/dem_params.hpp"
#include "sim/core/vec.hpp"

namespace granular::dem {

struct BinaryCollisionSetup {
  core::DemParams params;          ///< contact laws, integrator, dt / rtol (SI, as in a scene)
  double diameter = 4.8e-3;        ///< sigma [m]
  double density = 2500.0;         ///< rho_p [kg/m^3]
  double kappa = 0.4;              ///< I = kappa m sigma^2/4
  bool wall = false;               ///< sphere against a fixed plane (infinite mass, no spin)
  /// Stiffness of the sphere-plane contact relative to the sphere-sphere value (k_n or K_n).
  /// Hertz for a flat of the same material: sqrt(2) (THEORY.md §4.4); the paper prints 2.
  double wall_stiffness_factor = 1.0;
  double normal_speed = 1.0;       ///< relative normal impact speed V_n [m/s] (> 0)
  double tangential_speed = 0.0;   ///< relative tangential speed of sphere 0 along x [m/s]
  double spin = 0.0;               ///< initial omega_y of sphere 0 [1/s]
  /// Optional G_n(V) [kg/s] of V [m/s] replacing the power law of params (Hertz only).
  std::function<double(double)> damping;
  bool record_curve = true;        ///< keep the force-time curve
  double stop_time = 0.0;          ///< > 0: stop at this time [s] instead of at separation
  /// Overlap at t = 0 [m] (0: the contact starts at t = 0). With an initial overlap the run
  /// starts inside a contact approaching at normal_speed (smooth dynamics for order studies);
  /// contact_time then counts from t = 0.
  double initial_overlap = 0.0;
};

/// One step of the force-time curve (SI). Forces are those on sphere 0.
struct CurveSample {
  double t = 0.0;          ///< [s]
  double delta = 0.0;      ///< overlap [m]
  double delta_dot = 0.0;  ///< [m/s]
  double fn = 0.0;         ///< normal force magnitude (+ repulsive) [N]
  core::Vec3 force = core::Vec3::Zero();   ///< total contact force on sphere 0 [N]
  core::Vec3 normal_force = core::Vec3::Zero();  ///< its normal part [N]
};

struct BinaryCollisionResult {
  double dt = 0.0;                 ///< fixed step, or the initial step when adaptive [s]
  double contact_time = 0.0;       ///< [s] (NaN if the spheres did not separate)
  double peak_force = 0.0;         ///< max normal force [N]
  double max_overlap = 0.0;        ///< [m]
  double restitution = 0.0;        ///< e = -V_n'/V_n
  double tangential_restitution = 0.0;  ///< beta = -V_t'/V_t (contact point), 0 if V_t = 0
  double energy_initial = 0.0;     ///< kinetic + elastic energy [J]
  double energy_final = 0.0;       ///< at the end of the run [J]
  double impact_damping = 0.0;     ///< G_n (or m gamma_n/2) used for this contact [kg/s]
  double reduced_mass = 0.0;       ///< m/2 (spheres) or m (wall) [kg]
  double mass = 0.0;               ///< particle mass [kg]
  bool separated = false;
  std::int64_t steps = 0;
  std::int64_t force_evaluations = 0;
  double wall_seconds = 0.0;
  core::Vec3 final_velocity = core::Vec3::Zero();  ///< sphere 0 [m/s]
  core::Vec3 final_spin = core::Vec3::Zero();      ///< sphere 0 [1/s]
  std::vector<CurveSample> curve;
};

/// Runs one collision. Throws core::SceneError for invalid parameters.
[[nodiscard]] BinaryCollisionResult simulate_binary_collision(const BinaryCollisionSetup& s);

}  // namespace granular::dem
