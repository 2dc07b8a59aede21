#pragma once
/// @file engine.hpp
/// Event-driven hard-sphere engine (the paper's "modified hard-sphere model", SPEC §1).
///
/// Algorithm (reduced units sigma = m = 1):
///  - delayed-state streaming: particle i stores (x_i, v_i, t_i); its position at time t is
///    x_i + v_i (t - t_i), and it is only brought up to date when it takes part in an event;
///  - one pending event per particle (its earliest predicted collision or cell transit), in a
///    TournamentQueue (fan-out 8); collision predictions are invalidated lazily by per-particle collision
///    counters (a stale entry makes its owner re-predict when it reaches the top);
///  - a cell grid with cells >= sigma and >= 4 cells per axis; the hot data (x, v, t, id) is kept
///    in cell order per row of cells along x (CellRows, cell_rows.hpp), so each row's part of a
///    3x3x3 neighbourhood is one contiguous run of 64-byte records; particles also carry
///    internal labels in cell order (renewed every 50 events per particle), so neighbours are
///    close in every per-particle array. A prediction lists all candidates of its runs in one
///    flat list and tests them in one kernel call (scan_kernel.hpp: AVX2 when the CPU has it,
///    else portable scalar code; the same contact times either way). Under Lees-Edwards the layer of
///    cells across z = +-Lz/2 slides by the LE offset: each particle in the top (bottom) layer
///    also tracks the cell it occupies in the frame of the bottom (top) layer's grid (its "strip"
///    cell) and gets a strip-transit event when that changes, so the 3x3 neighbour cells across
///    the sliding face are always the right ones (no scan of the whole strip);
///  - Lees-Edwards boundaries: crossing z = +Lz/2 maps (x, z, v_x) to (x - d, z - Lz,
///    v_x - gamma_dot Lz) with d the LE offset, and pair minimum images include the same shift.
///
/// Collapse: with constant e < 1 dense systems can undergo inelastic collapse (infinitely many
/// collisions in finite time). In double precision a collapsing group ends after a few dozen
/// collisions with relative velocities rounded to exactly zero (a touching cluster). The engine
/// counts every collision that follows the particle's previous one by less than kCollapseGap
/// (EngineCounters::rapid; the run summary reports it and warns), and throws
/// core::SimulationError naming the particle and the time if one particle has more than
/// kCollapseCollisions such collisions in a row (time no longer advancing). The documented
/// regularisation is the TC model (Scene::collapse.tc, Luding & McNamara 1998): a collision
/// closer than tc to either partner's previous collision is elastic and frictionless. Between
/// walls under gravity it is required (core::validate): a loaded bed carries its weight by
/// collisions, at a rate ~ g h / v per grain for rattling speeds v, and only collisions that
/// conserve energy keep v from draining to zero (with friction left on in the window, a
/// sheared rough bed still collapsed). A bed then costs about N z / (2 tc) events per unit time.
#include <cstdint>
#include <memory>

#include "sim/core/engine.hpp"
#include "sim/core/scene.hpp"

namespace granular::edmd {

/// Consecutive collisions of one particle, each less than kCollapseGap * max(1, |t|) (reduced
/// time) after the previous, that count as inelastic collapse.
inline constexpr int kCollapseCollisions = 20000;
inline constexpr double kCollapseGap = 1e-10;

/// Builds the initial state described by the scene (placement, melt stage, velocities,
/// colours) and returns a ready engine. Reduced units: core::reduced_units(scene).
std::unique_ptr<core::Engine> make_engine(const core::Scene& scene);

/// Builds an engine around a given state (tests, restarts). The scene supplies the physics.
std::unique_ptr<core::Engine> make_engine(const core::Scene& scene,
                                          const core::ParticleState& state);

/// Initial state of a scene in reduced units (used by make_engine, and by the DEM engine).
core::ParticleState initial_state(const core::Scene& scene);

/// Cells per axis of the engine's grid for box edges L (reduced) and n particles: at least one
/// diameter wide; in a dilute box (more than 64 cells per particle, phi < 0.008) all cells are
/// widened by one factor, so that the grid's memory and the transits scale with N rather than
/// with the volume. The engine needs at least 4 per axis (it refuses smaller boxes).
[[nodiscard]] core::Int3 grid_cells(const core::Vec3& L, std::size_t n);

}  // namespace granular::edmd
