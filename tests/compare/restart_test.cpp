/// Tier: regression. A run that is checkpointed and resumed continues bit for bit, and the
/// driver writes the files and keys the issue asks for.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "compare/run_driver.hpp"
#include "sim/io/checkpoint.hpp"
#include "tests/support/scene_builders.hpp"

namespace granular {
namespace {

namespace fs = std::filesystem;

core::Scene restart_scene(double strain) {
  core::Scene s = test::sheared_gas(500, 0.3, 77);
  s.restitution = core::ImpactVelocityRestitution{0.84, 0.5};
  s.run.duration = strain / 2.0;  // gamma_dot = 2 1/s
  s.output.sample_interval = 0.05;
  s.output.checkpoint_interval = 1.0;  // every 2 strain units
  s.output.progress_interval_s = 1e9;
  return s;
}

TEST(Restart, ResumedRunContinuesBitForBit) {
  const fs::path dir = fs::temp_directory_path() / "granular_restart_test";
  fs::remove_all(dir);
  compare::RunOptions opt;
  opt.quiet = true;
  // A: 4 strain units straight (checkpoint + re-synchronisation at strain 2).
  opt.out_dir = (dir / "a").string();
  compare::run_scene(restart_scene(4.0), opt);
  // B: stop at strain 2; C: resume B to strain 4.
  opt.out_dir = (dir / "b").string();
  compare::run_scene(restart_scene(2.0), opt);
  opt.out_dir = (dir / "c").string();
  opt.resume_from = (dir / "b" / "checkpoint.h5").string();
  compare::run_scene(restart_scene(4.0), opt);

  const io::CheckpointData a = io::read_checkpoint((dir / "a" / "checkpoint.h5").string());
  const io::CheckpointData c = io::read_checkpoint((dir / "c" / "checkpoint.h5").string());
  ASSERT_EQ(a.state.size(), c.state.size());
  EXPECT_EQ(a.state.time, c.state.time);
  for (std::size_t i = 0; i < a.state.size(); ++i) {
    ASSERT_EQ(a.state.x[i], c.state.x[i]) << "particle " << i;  // exact, not approximate
    ASSERT_EQ(a.state.v[i], c.state.v[i]) << "particle " << i;
    ASSERT_EQ(a.state.image[i], c.state.image[i]) << "particle " << i;
  }
  EXPECT_EQ(a.counters.collisions, c.counters.collisions);
  EXPECT_EQ(a.accumulators.at("basic.T"), c.accumulators.at("basic.T"));

  // summary.json carries the keys.
  std::ifstream f(dir / "a" / "summary.json");
  const auto j = nlohmann::json::parse(f);
  for (const char* key : {"n_particles", "solid_fraction", "events", "collisions",
                          "events_per_second", "collisions_per_second", "wall_time_s", "T_star",
                          "T_star_xx", "T_star_yy", "T_star_zz", "T_star_rot",
                          "mean_free_time_star", "collision_rate_star", "P_star", "code_version",
                          "scene"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j.contains("T_star_err") && j.contains("P_star_err"));
  EXPECT_TRUE(fs::exists(dir / "a" / "trajectory.h5"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace granular
