/// @file engine_hertz.cpp
/// The four DEM engines with the Hertz normal law with G_n(V) (see engine_builders.hpp).
#include "sim/dem/engine_builders.hpp"

namespace granular::dem {

std::unique_ptr<core::Engine> build_hertz(const ReducedLaws& laws, const EngineSettings& set,
                                          const core::ParticleState& state) {
  return builders::with_tangential(laws.hertz, laws, set, state);
}

}  // namespace granular::dem
