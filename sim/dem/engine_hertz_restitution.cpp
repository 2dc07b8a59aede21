/// @file engine_hertz_restitution.cpp
/// The four DEM engines with the constant-restitution Hertz normal law (see engine_builders.hpp).
#include "sim/dem/engine_builders.hpp"

namespace granular::dem {

std::unique_ptr<core::Engine> build_hertz_restitution(const ReducedLaws& laws,
                                                      const EngineSettings& set,
                                                      const core::ParticleState& state) {
  return builders::with_tangential(laws.hertz_restitution, laws, set, state);
}

}  // namespace granular::dem
