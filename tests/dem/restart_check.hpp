#pragma once
/// @file restart_check.hpp
/// Shared by the DEM engine tests: bit-for-bit state comparison and the restart check (a run
/// stopped at t1, restored into another engine and continued to t2 ends as the straight run).
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>

#include "sim/core/engine.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/make_engine.hpp"

namespace granular::dem::testing {

inline bool bitwise_equal(const core::ParticleState& a, const core::ParticleState& b) {
  if (a.size() != b.size() || a.time != b.time || a.box.le_offset != b.box.le_offset) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a.x[i] != b.x[i] || a.v[i] != b.v[i] || a.omega[i] != b.omega[i] || a.image[i] != b.image[i])
      return false;
  return true;
}

/// Runs `sc` (seed 11) straight to t2 = steps2 time steps, and again stopped at t1 = steps1,
/// restored into an engine built from another seed and continued to t2; expects the same final
/// state and counters. The straight run makes the same advance_to calls (the driver samples at
/// t1 and writes the checkpoint there): advance_to snaps the clock to t1 in both. Returns the
/// straight run's engine.
inline std::unique_ptr<core::Engine> expect_restart_bit_exact(const core::Scene& sc, int steps1,
                                                              int steps2,
                                                              const std::string& label) {
  auto a = make_engine(sc, 11);
  const double dt = dynamic_cast<DemEngine&>(*a).time_step();
  const double t1 = steps1 * dt, t2 = steps2 * dt;
  a->advance_to(t1);
  a->advance_to(t2);
  auto b = make_engine(sc, 11);
  b->advance_to(t1);
  const core::ParticleState mid = b->state();
  const core::RestartExtra extra = b->restart_extra();
  auto c = make_engine(sc, 99);  // different initial state, replaced by restore
  c->restore(mid, extra);
  c->advance_to(t2);
  EXPECT_TRUE(bitwise_equal(a->state(), c->state())) << label;
  EXPECT_EQ(a->counters().collisions, c->counters().collisions) << label;
  EXPECT_EQ(a->counters().wall_collisions, c->counters().wall_collisions) << label;
  return a;
}

}  // namespace granular::dem::testing
