#pragma once
/// @file scene_builders.hpp
/// Canonical small scenes built in code for tests (SI values; sigma = 1 mm, m from rho).
#include "sim/core/scene.hpp"

namespace granular::test {

/// Elastic or inelastic smooth spheres in a periodic box with Maxwellian velocities at
/// theta = 1e-4 m^2/s^2 (so the reduced time unit is sigma/sqrt(theta) = 0.1 s).
inline core::Scene periodic_gas(std::int64_t n, double phi, double e, std::uint64_t seed) {
  core::Scene s;
  s.particles.count = n;
  s.particles.diameter = 1e-3;
  s.particles.density = 2500.0;
  s.particles.mass = 2500.0 * 3.14159265358979323846 * 1e-9 / 6.0;
  s.particles.solid_fraction = phi;
  s.restitution = core::ConstantRestitution{e};
  s.boundary = core::Periodic{};
  s.initial.placement = core::Placement::kFccMelt;
  s.initial.melt_collisions_per_particle = 5.0;
  s.initial.velocity = core::VelocityInit::kMaxwell;
  s.initial.temperature = 1e-4;
  s.initial.colouring = core::Colouring::kSingle;
  s.run.duration = 1.0;
  s.seed = seed;
  return s;
}

/// Lees-Edwards simple shear at gamma_dot = 2 1/s with the paper's initial profile.
inline core::Scene sheared_gas(std::int64_t n, double phi, std::uint64_t seed) {
  core::Scene s = periodic_gas(n, phi, 0.9, seed);
  s.boundary = core::LeesEdwards{2.0};
  s.initial.velocity = core::VelocityInit::kPaperShear;
  s.initial.colouring = core::Colouring::kHalves;
  return s;
}

}  // namespace granular::test
