/// @file engine_linear.cpp
/// The four DEM engines with the linear (Kelvin) normal law (see engine_builders.hpp).
#include "sim/dem/engine_builders.hpp"

namespace granular::dem {

std::unique_ptr<core::Engine> build_linear(const ReducedLaws& laws, const EngineSettings& set,
                                           const core::ParticleState& state) {
  return builders::with_tangential(laws.linear, laws, set, state);
}

}  // namespace granular::dem
