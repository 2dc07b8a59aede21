/// @file make_engine.cpp
/// The scene's DEM choices become engine settings here, and the normal law picks one of the
/// builders of engine_builders.hpp (each compiled in its own file).
#include "sim/dem/make_engine.hpp"

#include <cmath>

#include "sim/core/error.hpp"
#include "sim/core/walls.hpp"
#include "sim/dem/engine_builders.hpp"
#include "sim/dem/initial_state.hpp"

namespace granular::dem {
namespace {

/// Characteristic impact speed (reduced): twice the largest peculiar speed, at least 5 sigma
/// gamma_dot (dense sheared flows reach T* ~ 1), floor 1e-3.
double characteristic_speed(const core::ParticleState& s) {
  double c2 = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    core::Vec3 c = s.v[i];
    c[0] -= s.box.flow_offset + s.box.shear_rate * s.x[i][2];
    c2 = std::max(c2, c.squaredNorm());
  }
  return std::max({2.0 * std::sqrt(c2), 5.0 * s.box.shear_rate, 1e-3});
}

}  // namespace

std::unique_ptr<core::Engine> make_engine(const core::Scene& scene,
                                          const core::ParticleState& state) {
  const core::UnitSystem u = core::reduced_units(scene);
  const ReducedLaws laws = reduce(scene.dem, u);
  EngineSettings set;
  set.inertia = scene.particles.kappa / 4.0;
  set.skin = scene.dem.skin;
  set.max_overlap = scene.dem.max_overlap;
  set.threads = scene.dem.threads;
  set.time_unit = u.time;
  set.v_char = characteristic_speed(state);
  set.adaptive = laws.integrator == IntegratorKind::kDopri5 && scene.dem.rtol > 0.0;
  if (state.box.bounded) {
    set.walls = core::make_walls(scene);
    set.gravity = scene.gravity() * (u.time * u.time / u.length);
    if (std::get<core::Walls>(scene.boundary).top_loaded()) {
      const core::LoadedWall w = core::loaded_wall(scene);
      set.top_loaded = true;
      set.top_mass = w.mass;
      set.top_load = w.load;
      set.spring_constant = w.spring_constant;
    }
  }
  set.rtol = scene.dem.rtol;
  set.atol = scene.dem.atol > 0.0 ? scene.dem.atol : scene.dem.rtol * 1e-3;
  if (scene.dem.dt > 0.0) {
    set.dt = scene.dem.dt / u.time;
  } else {
    set.dt = contact_time_estimate(laws, set.v_char) / scene.dem.dt_fraction_of_tc;
  }
  if (set.top_loaded) {
    // The wall on its spring is an oscillator of period 2 pi sqrt(M/K): resolve it.
    const double period = 2.0 * 3.141592653589793 * std::sqrt(set.top_mass / set.spring_constant);
    if (!(set.dt <= period / 50.0))
      throw core::SceneError("boundary.spring_constant", core::format_value(
                                 std::get<core::Walls>(scene.boundary).spring_constant) + " N/m",
                             "the loaded wall's spring period 2 pi sqrt(M/K) = " +
                                 core::format_value(period * u.time) +
                                 " s is shorter than 50 time steps (dt = " +
                                 core::format_value(set.dt * u.time) +
                                 " s, from dem.dt, or from the contact time of dem.hertz_kn or "
                                 "dem.kn); lower it, raise boundary.top_mass or shorten dt");
  }
  // Land on the sample times with whole steps.
  const double si = scene.output.sample_interval / u.time;
  if (si > 0.0 && !set.adaptive && si > set.dt) set.dt = si / std::ceil(si / set.dt - 1e-9);
  switch (laws.normal_kind) {
    case NormalKind::kLinear: return build_linear(laws, set, state);
    case NormalKind::kHertz: return build_hertz(laws, set, state);
    case NormalKind::kHertzRestitution: return build_hertz_restitution(laws, set, state);
  }
  throw core::SceneError("dem.normal_model", "?", "unknown");
}

std::unique_ptr<core::Engine> make_engine(const core::Scene& scene, std::uint64_t seed) {
  validate_params(scene.dem);
  return make_engine(scene, initial_state(scene, seed));
}

}  // namespace granular::dem
