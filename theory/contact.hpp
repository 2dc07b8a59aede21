#pragma once
/// @file contact.hpp
/// Two-body normal impact of soft spheres: closed forms (Hertz, linear spring-dashpot) and the
/// numerical reference for any damped force law, obtained by integrating the contact ODE
///   mu d^2(delta)/dt^2 = -F(delta, d(delta)/dt, V),   delta(0) = 0, d(delta)/dt(0) = V > 0,
/// with ARKODE ERKStep (Dormand-Prince 5(4), ARKODE_DORMAND_PRINCE_7_4_5) and root finding for the
/// end of contact. This is the reference the DEM engine is tested against.
/// Plain SI doubles in (kg, m, s, N), a struct out. delta = overlap, mu = reduced mass
/// m1 m2/(m1 + m2) (m/2 for identical spheres, m for a sphere on an immovable wall).
#include <functional>
#include <vector>

namespace granular::theory {

/// Closed-form Hertz impact for F = K delta^(3/2) (no damping, e = 1). Energy conservation
/// (1/2) mu V^2 = (2/5) K delta_max^(5/2) gives
///   delta_max = (5 mu V^2/(4 K))^(2/5),  F_max = K delta_max^(3/2),
///   T_c = 2 (delta_max/V) (2/5) B(2/5, 1/2) = 3.2181 (mu/K)^(2/5) V^(-1/5)
/// (B the Beta function; SPEC.md §2, derived there from the paper's 4.347[m
/// gamma/sigma^(1/2)]^(2/5) v^(-1/5) convention). mu > 0 kg, K > 0 N/m^(3/2), V > 0 m/s.
struct HertzImpact {
  double contact_time = 0.0;  ///< s
  double max_overlap = 0.0;   ///< m
  double peak_force = 0.0;    ///< N
};
HertzImpact hertz_impact(double reduced_mass, double stiffness, double impact_speed);

/// The dimensionless Hertz duration coefficient 2 (5/4)^(2/5) (2/5) B(2/5, 1/2) = 3.21810...
double hertz_contact_time_coefficient();

/// Hertz stiffness K = (4/3) E* sqrt(R*) (Pa m^(1/2)) from the effective modulus E* (Pa) and
/// effective radius R* (m) (Johnson 1985).
double hertz_stiffness(double effective_modulus, double effective_radius);
/// Identical spheres of diameter sigma: E* = E/(2(1-nu^2)), R* = sigma/4 => K = sigma^(1/2)/(3
/// gamma_Y), gamma_Y = (1-nu^2)/E (the seed's sphere-sphere K_n). 0 <= nu < 0.5.
double hertz_stiffness_identical_spheres(double youngs_modulus, double poisson_ratio, double sigma);
/// Sphere on a flat of the same material: E* = E/(2(1-nu^2)), R* = sigma/2 => K = sqrt(2)
/// sigma^(1/2)/(3 gamma_Y). (The seed prints 2 sigma^(1/2)/(3 gamma_Y); this function follows Hertz
/// theory for an elastic flat of the same material, THEORY.md §4.4.)
double hertz_stiffness_sphere_flat(double youngs_modulus, double poisson_ratio, double sigma);

/// Closed forms of the linear Kelvin (spring-dashpot) contact F = k delta + c d(delta)/dt with
/// reduced mass mu, under-damped (c^2 < 4 k mu), contact ending at delta = 0:
///   omega = sqrt(k/mu - (c/(2 mu))^2),  t_c = pi/omega,  e = exp(-(c/(2 mu)) t_c).
/// Throws std::invalid_argument if over- or critically damped (the overlap never returns to 0).
struct SpringDashpot {
  double contact_time = 0.0;  ///< s
  double restitution = 0.0;   ///< -
};
SpringDashpot kelvin_closed_form(double reduced_mass, double stiffness, double damping);

/// The seed's linear model (Eq. 12, Haff & Werner): F = k_n delta + (1/2) m gamma_n d(delta)/dt for
/// two identical spheres of mass m (reduced mass m/2):
///   t_c = pi (2 k_n/m - gamma_n^2/4)^(-1/2),  e = exp(-gamma_n t_c/2).
/// Paper glass values k_n = 6e4 kg/s^2, gamma_n = 3162 1/s, sigma = 4.8 mm, rho = 2500 kg/m^3
/// give t_c = 1.09e-4 s and e = 0.841.
SpringDashpot linear_spring_dashpot(double k_n, double gamma_n, double mass);

/// Sphere mass m = rho pi sigma^3/6 (kg) from density (kg/m^3) and diameter (m).
double sphere_mass(double density, double sigma);

/// Velocity-dependent Hertz damping coefficient of the seed (Sec. II B, 4.8 mm glass):
///   G_n(V) = c1 (V/V0)^p1 + c2 (V/V0)^p2  (kg/s),  default c1 = 1.36, p1 = 3/5, c2 = 0.063, p2
///   = 2.8.
/// V is the impact (initial normal relative) speed stored per contact; V0 > 0 is configurable
/// (the OCR does not fix it).
struct HertzDampingCoefficient {
  double reference_speed = 1.0;  ///< V0 (m/s)
  double c1 = 1.36;              ///< kg/s
  double p1 = 0.6;
  double c2 = 0.063;  ///< kg/s
  double p2 = 2.8;
  [[nodiscard]] double operator()(double impact_speed) const;
};

/// Generic normal force law F(delta, d(delta)/dt, V) in N, positive = repulsive. It is called for
/// delta slightly below 0 while the end of contact is located, and must be continued smoothly
/// there (the built-in laws continue the elastic part as an odd function of delta); the
/// trajectory after the end of contact is discarded.
using NormalForceLaw =
    std::function<double(double overlap, double overlap_rate, double impact_speed)>;

/// F = k delta + c d(delta)/dt (k N/m, c kg/s).
NormalForceLaw linear_kelvin_law(double stiffness, double damping);
/// F = K delta^(3/2) + G d(delta)/dt, G = damping(V) (K N/m^(3/2)); pass G = 0 for pure Hertz.
NormalForceLaw damped_hertz_law(double stiffness, const HertzDampingCoefficient& damping);
/// Pure Hertz, F = K delta^(3/2).
NormalForceLaw hertz_law(double stiffness);

enum class EndOfContact {
  overlap_zero,  ///< contact ends when delta returns to 0 (the convention of the closed forms)
  force_zero,    ///< contact ends when F returns to 0 (no tensile force; e.g. Kelvin ends early)
};

struct ContactOptions {
  EndOfContact end = EndOfContact::overlap_zero;
  double relative_tolerance = 1e-11;  ///< ARKODE tolerance in the scaled variables
  bool record_curve = false;          ///< fill ContactResult::curve
  int samples = 2000;                 ///< uniform samples over the contact (peak force and curve)
  double max_duration_factor = 1e3;   ///< give up after this many characteristic times
                                      ///< (a Hertz contact lasts ~3 of them)
};

struct ContactSample {
  double time = 0.0;          ///< s
  double overlap = 0.0;       ///< m
  double overlap_rate = 0.0;  ///< m/s
  double force = 0.0;         ///< N
};

struct ContactResult {
  double contact_time = 0.0;  ///< s
  double restitution = 0.0;   ///< -(d delta/dt at the end)/V
  double peak_force = 0.0;    ///< max F over the contact (parabolic refinement of the samples), N
  double max_overlap = 0.0;   ///< from the root of d(delta)/dt = 0, m
  double time_scale = 0.0;    ///< characteristic time used for scaling (s)
  long steps = 0;             ///< ARKODE steps (both passes)
  std::vector<ContactSample> curve;  ///< force-time curve, if requested
};

/// Integrates the contact ODE. Throws std::invalid_argument for bad input (mu, V <= 0, a law
/// with no repulsive elastic part) and std::runtime_error if the contact does not end within
/// max_duration_factor characteristic times or ARKODE fails.
ContactResult integrate_contact(const NormalForceLaw& law, double reduced_mass, double impact_speed,
                                const ContactOptions& options = {});

}  // namespace granular::theory
