#pragma once
/// @file engine_builders.hpp
/// Where the scene's DEM choices become template parameters (internal to sim/dem). Supported
/// instantiations: {LinearNormal, HertzNormal, HertzRestitutionNormal} x {NoTangential,
/// ViscousCoulomb, ImpactViscousCoulomb, MindlinSpring}; the integrator is chosen at run time
/// (per step, not per pair). Each normal law's four engines are compiled in their own file
/// (engine_linear.cpp, engine_hertz.cpp, engine_hertz_restitution.cpp), so the instantiations
/// build in parallel.
#include <cmath>
#include <memory>
#include <type_traits>

#include "sim/core/error.hpp"
#include "sim/dem/engine_impl.hpp"

namespace granular::dem {

/// The engine for the scene's tangential law with the linear, Hertz (G_n(V)) or
/// constant-restitution Hertz normal law of `laws`.
std::unique_ptr<core::Engine> build_linear(const ReducedLaws& laws, const EngineSettings& set,
                                           const core::ParticleState& state);
std::unique_ptr<core::Engine> build_hertz(const ReducedLaws& laws, const EngineSettings& set,
                                          const core::ParticleState& state);
std::unique_ptr<core::Engine> build_hertz_restitution(const ReducedLaws& laws,
                                                      const EngineSettings& set,
                                                      const core::ParticleState& state);

namespace builders {

using namespace contact;

/// The normal law of a grain against an immovable body: reduced mass m (not m/2) where the law
/// uses it, and the Hertz stiffness of the contact's geometry, K_n ~ sqrt(R_eff) with R_eff =
/// sigma sigma_w / (2 (sigma + sigma_w)) against a wall particle (sigma_w = sigma: the grains'
/// own K_n) and sigma/2 against the flat backstop (sqrt(2) K_n). The same material on both
/// sides; the linear law's k_n is a per-contact constant and stays.
template <class Normal>
Normal against_wall(Normal law, double r_eff_ratio) {
  if constexpr (!std::is_same_v<Normal, LinearNormal>) law.kn *= std::sqrt(r_eff_ratio);
  if constexpr (std::is_same_v<Normal, HertzRestitutionNormal>) law.reduced_mass = 1.0;
  return law;
}

template <class Normal, class Tangential>
std::unique_ptr<core::Engine> build(const Normal& normal, const Tangential& tangential,
                                    const ReducedLaws& laws, const EngineSettings& set,
                                    const core::ParticleState& state) {
  using M = ContactModel<Normal, Tangential>;
  const double sw = set.walls.empty() ? 1.0 : set.walls.front().diameter;
  const M site{against_wall(normal, 2.0 * sw / (1.0 + sw)), tangential};
  const M plane{against_wall(normal, 2.0), tangential};
  return std::make_unique<Engine<M>>(M{normal, tangential}, site, plane, laws, set, state);
}

template <class Normal>
std::unique_ptr<core::Engine> with_tangential(const Normal& normal, const ReducedLaws& laws,
                                              const EngineSettings& set,
                                              const core::ParticleState& state) {
  switch (laws.tangential_kind) {
    case TangentialKind::kNone: return build(normal, NoTangential{}, laws, set, state);
    case TangentialKind::kViscousCoulomb: return build(normal, laws.viscous, laws, set, state);
    case TangentialKind::kEq20: return build(normal, laws.eq20, laws, set, state);
    case TangentialKind::kMindlin: return build(normal, laws.mindlin, laws, set, state);
  }
  throw core::SceneError("dem.tangential_model", "?", "unknown");
}

}  // namespace builders
}  // namespace granular::dem
