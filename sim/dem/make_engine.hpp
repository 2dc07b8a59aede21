#pragma once
/// @file make_engine.hpp
/// Factory of the soft-sphere DEM engine (the paper's "particle dynamics model", Sec. II B).
/// The scene's [dem] table (core::DemParams) picks the normal law, the tangential law and the
/// integrator once; the engine is a template on the contact model (see engine.hpp).
#include <cstdint>
#include <memory>

#include "sim/core/engine.hpp"
#include "sim/core/scene.hpp"

namespace granular::dem {

/// Builds the initial state of the scene (initial_state.hpp) and returns a ready engine in
/// reduced units (length sigma, mass m, time core::reduced_units(scene).time). Throws
/// core::SceneError for invalid [dem] parameters or a box smaller than 2 (sigma + skin).
std::unique_ptr<core::Engine> make_engine(const core::Scene& scene, std::uint64_t seed);

/// The same around a given state (tests, restarts from another engine's state).
std::unique_ptr<core::Engine> make_engine(const core::Scene& scene,
                                          const core::ParticleState& state);

}  // namespace granular::dem
