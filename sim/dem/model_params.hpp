#pragma once
/// @file model_params.hpp
/// DemParams (SI) -> contact laws in reduced units (length sigma, mass m, time t_u), parameter
/// validation, and contact-time estimates for the automatic time step.
#include <string>

#include "sim/core/dem_params.hpp"
#include "sim/core/state.hpp"
#include "sim/dem/contact/contact_model.hpp"

namespace granular::dem {

enum class NormalKind { kLinear, kHertz, kHertzRestitution };
enum class TangentialKind { kNone, kViscousCoulomb, kEq20, kMindlin };
enum class IntegratorKind { kVerlet, kDopri5 };

/// Every contact law of a DemParams, in reduced units. Conversions (M = particle mass,
/// sigma, T = time unit): k_n T^2/M; c = gamma_n T/2 (c = m gamma_n/2 with m = 1);
/// eta = gamma_s T/2; K_n sigma^(1/2) T^2/M; G_n coefficients T/M; V0 T/sigma; the constant-e
/// Hertz law's alpha(e) is dimensionless (its g = alpha sqrt(m_eff K_n) is in reduced units).
struct ReducedLaws {
  NormalKind normal_kind = NormalKind::kLinear;
  TangentialKind tangential_kind = TangentialKind::kNone;
  IntegratorKind integrator = IntegratorKind::kVerlet;
  contact::LinearNormal linear;
  contact::HertzNormal hertz;
  contact::HertzRestitutionNormal hertz_restitution;
  contact::ViscousCoulomb viscous;
  contact::ImpactViscousCoulomb eq20;
  contact::MindlinSpring mindlin;
};

/// Throws core::SceneError (key "dem.<field>") on the first invalid field.
void validate_params(const core::DemParams& p);

/// Converts the SI parameters into reduced units. Calls validate_params first.
[[nodiscard]] ReducedLaws reduce(const core::DemParams& p, const core::UnitSystem& units);

/// Binary contact time (reduced units) of the chosen normal law for two equal spheres of unit
/// mass (reduced mass 1/2, or 1 against a wall) at normal impact speed v: the Kelvin t_c, or
/// Hertz's elastic T_c(v) (the damping shortens it slightly).
[[nodiscard]] double contact_time_estimate(const ReducedLaws& laws, double v,
                                           double reduced_mass = 0.5);

/// Human-readable names, for messages and reports.
[[nodiscard]] std::string to_string(NormalKind k);
[[nodiscard]] std::string to_string(TangentialKind k);
[[nodiscard]] std::string to_string(IntegratorKind k);

}  // namespace granular::dem
