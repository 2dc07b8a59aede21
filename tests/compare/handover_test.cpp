// Tier T1 (regression, ~5 s): a run that starts from another run's state (initial.from,
// sim/io/handover.hpp). Continuing a run between walls through a hand-over follows the
// uninterrupted run (the walls' displacement is carried over); velocities and spins are converted
// between the scenes' time units; a source that does not fit the scene is refused naming the
// mismatch, and a state that overlaps the walls naming the particles.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>

#include "compare/run_driver.hpp"
#include "sim/core/error.hpp"
#include "sim/core/walls.hpp"
#include "sim/io/checkpoint.hpp"
#include "sim/io/handover.hpp"
#include "sim/io/scene_file.hpp"

namespace granular::compare {
namespace {

namespace fs = std::filesystem;

/// A shipped scene shrunk to `count` grains and `strain` units of production, no files but the
/// checkpoint.
core::Scene short_run(const std::string& file, const std::string& count, double strain,
                      std::vector<io::Override> extra) {
  std::vector<io::Override> o = {{"particles.count", count},
                                 {"run.equilibration_strain", "0"},
                                 {"run.duration_strain", std::to_string(strain)},
                                 {"output.sample_interval_strain", "0.05"},
                                 {"output.snapshot_interval_strain", "0"},
                                 {"output.checkpoint_interval_strain", "0"}};
  o.insert(o.end(), extra.begin(), extra.end());
  return io::load_scene(std::string(GRANULAR_SOURCE_DIR) + "/data/scenes/" + file, o);
}

/// The Fig. 12 scene with 2000 grains (about 16 sigma x 16 sigma faces).
core::Scene fig12(double strain, std::vector<io::Override> extra = {}) {
  return short_run("bounded_fig12.toml", "2000", strain, std::move(extra));
}

/// The largest position (periodic along the first `periodic` axes) and velocity differences.
std::pair<double, double> largest_differences(const core::ParticleState& a, const core::ParticleState& b,
                                              int periodic) {
  EXPECT_EQ(a.size(), b.size());
  if (a.size() != b.size()) return {INFINITY, INFINITY};
  const core::Vec3 L = a.box.length;
  double dx = 0.0, dv = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    core::Vec3 d = a.x[i] - b.x[i];
    for (int k = 0; k < periodic; ++k) d[k] -= L[k] * std::round(d[k] / L[k]);
    dx = std::max(dx, d.cwiseAbs().maxCoeff());
    dv = std::max(dv, (a.v[i] - b.v[i]).cwiseAbs().maxCoeff());
  }
  return {dx, dv};
}

class Handover : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("granular_handover_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// Runs `s` into dir_/name and returns its final checkpoint's path.
  std::string run(const core::Scene& s, const std::string& name) {
    RunOptions o;
    o.quiet = true;
    o.out_dir = (dir_ / name).string();
    (void)run_scene(s, o);
    return o.out_dir + "/checkpoint.h5";
  }
  fs::path dir_;
};

TEST_F(Handover, ContinuingBetweenWallsFollowsTheUninterruptedRun) {
  const std::string whole = run(fig12(2.05), "whole");
  const std::string first = run(fig12(2.0), "first");
  const std::string second = run(fig12(0.05, {{"initial.from", '"' + first + '"'}}), "second");
  const io::CheckpointData a = io::read_checkpoint(whole), b = io::read_checkpoint(second);
  ASSERT_EQ(a.state.size(), b.state.size());
  // The two runs process the same collisions; they differ only by rounding (the second's clock
  // starts at 0, its walls at the shift of t* = 2), which over 0.05 strain stays near 1e-12.
  // A wall at the wrong place changes the collisions of every grain beside it (order 1).
  const auto [dx, dv] = largest_differences(a.state, b.state, 2);
  EXPECT_LT(dx, 1e-8);
  EXPECT_LT(dv, 1e-8);
  EXPECT_NEAR(b.state.time, 0.05, 1e-12);
}

/// The default Lees-Edwards scene with 1000 grains.
core::Scene sheared(double strain, std::vector<io::Override> extra = {}) {
  return short_run("default.toml", "1000", strain, std::move(extra));
}

TEST_F(Handover, ContinuingALeesEdwardsRunKeepsItsImageOffset) {
  // At strain 1.3 the images across z are displaced by 0.3 Lx: the new run starts there.
  const std::string whole = run(sheared(1.35), "whole");
  const std::string first = run(sheared(1.3), "first");
  const std::string second = run(sheared(0.05, {{"initial.from", '"' + first + '"'}}), "second");
  const io::CheckpointData a = io::read_checkpoint(whole), b = io::read_checkpoint(second),
                           f = io::read_checkpoint(first);
  EXPECT_NEAR(f.state.box.le_offset, 0.3 * f.state.box.length[0], 1e-9);
  EXPECT_EQ(b.state.box.le_offset_t0, f.state.box.le_offset);
  EXPECT_NEAR(b.state.box.le_offset, a.state.box.le_offset, 1e-12);
  // Same collisions, rounding apart (the second clock starts at 0): an offset lost at the
  // hand-over would change every collision across z = +-Lz/2 (order 1).
  const auto [dx, dv] = largest_differences(a.state, b.state, 3);
  EXPECT_LT(dx, 1e-8);
  EXPECT_LT(dv, 1e-8);
}

TEST_F(Handover, ARunWithAStartOffsetResumesBitForBit) {
  const std::string first = run(sheared(1.3), "first");
  const auto from = io::Override{"initial.from", '"' + first + '"'};
  const std::string whole = run(sheared(0.4, {from}), "whole");
  const std::string part = run(sheared(0.2, {from}), "part");
  RunOptions o;
  o.quiet = true;
  o.out_dir = (dir_ / "part").string();
  o.resume_from = part;
  (void)run_scene(sheared(0.4, {from}), o);
  const io::CheckpointData a = io::read_checkpoint(whole), b = io::read_checkpoint(part);
  EXPECT_EQ(a.state.box.le_offset, b.state.box.le_offset);
  EXPECT_EQ(b.state.box.le_offset_t0, a.state.box.le_offset_t0);
  ASSERT_EQ(a.state.size(), b.state.size());
  for (std::size_t i = 0; i < a.state.size(); ++i) {
    ASSERT_EQ(a.state.x[i], b.state.x[i]) << i;
    ASSERT_EQ(a.state.v[i], b.state.v[i]) << i;
  }
}

TEST_F(Handover, ConvertsVelocitiesAndStartsSpinsOfRoughGrains) {
  const std::string src = run(fig12(1.0), "src");
  const io::CheckpointData ck = io::read_checkpoint(src);
  // Twice the shear rate: the reduced velocity unit sigma gamma_dot doubles, the walls move
  // twice as fast, and where they stand is carried over.
  const core::Scene target = fig12(1.0, {{"boundary.shear_rate", "\"4 1/s\""},
                                         {"collision.tangential", "\"rough\""},
                                         {"collision.mu", "0.4"},
                                         {"collision.beta0", "0.4"}});
  const core::ParticleState s = io::handover_state(target, src);
  ASSERT_EQ(s.size(), ck.state.size());
  EXPECT_EQ(s.time, 0.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s.x[i], ck.state.x[i]);
    EXPECT_NEAR((s.v[i] - 0.5 * ck.state.v[i]).norm(), 0.0, 1e-15 * ck.state.v[i].norm());
    EXPECT_EQ(s.omega[i], core::Vec3::Zero());
    EXPECT_EQ(s.species[i], ck.state.species[i]);
  }
  const std::vector<core::Wall> walls = core::make_walls(fig12(1.0));
  for (std::size_t w = 0; w < 2; ++w) {
    double d = walls[w].velocity_x * ck.state.time;
    d -= s.box.length[0] * std::floor(d / s.box.length[0]);
    EXPECT_NEAR(s.box.wall_shift_x[w], d, 1e-12) << w;
  }
  EXPECT_EQ(s.box.flow_offset, 0.0);
  EXPECT_EQ(s.box.shear_rate, 1.0);
}

TEST_F(Handover, HardSpheresThenDemBetweenWallsUnderALoadedWall) {
  // The paper's sequence (Sec. IV B): a hard-sphere run orders the grains, and the DEM engine
  // with friction continues from its checkpoint, here under a loaded, spring-driven top wall.
  // The touching hard spheres start with no overlap (no error); the grains press on both walls
  // at once (no gravity in this scene: the sheared fluid's pressure), and the loaded wall's
  // spring stress is reported.
  const std::string src = run(fig12(0.5), "hard");
  const core::Scene dem = fig12(0.004, {{"engine", "\"dem\""},
                                        {"initial.from", '"' + src + '"'},
                                        {"dem.normal_model", "\"hertz\""},
                                        {"dem.hertz_damping", "\"restitution\""},
                                        {"dem.tangential_model", "\"mindlin\""},
                                        {"dem.mu", "0.4"},
                                        {"dem.integrator", "\"verlet\""},
                                        {"dem.rtol", "0"},
                                        {"output.sample_interval_strain", "0.001"},
                                        {"output.wall_stress_interval_strain", "0.0005"},
                                        {"boundary.top_wall", "\"load\""},
                                        {"boundary.top_mass", "\"0.1 kg\""},
                                        {"boundary.top_load", "\"1 N\""},
                                        {"boundary.spring_constant", "\"1000 N/m\""}});
  RunOptions o;
  o.quiet = true;
  o.out_dir = (dir_ / "dem").string();
  const RunResult r = run_scene(dem, o);
  const auto j = nlohmann::json::parse(r.summary_json);
  EXPECT_EQ(j.at("engine"), "dem");
  EXPECT_GT(j.at("contact_number").get<double>(), 0.0);
  EXPECT_GT(j.at("wall_collisions").get<double>(), 10.0);
  EXPECT_GT(j.at("walls").at("bottom").at("P_zz_star").get<double>(), 0.0);
  EXPECT_GT(j.at("walls").at("top").at("P_zz_star").get<double>(), 0.0);
  EXPECT_TRUE(j.at("walls").at("top").contains("spring_star"));
  const io::CheckpointData ck = io::read_checkpoint(o.out_dir + "/checkpoint.h5");
  EXPECT_EQ(ck.state.size(), 2000u);
}

TEST_F(Handover, RefusesASourceThatDoesNotFitAndNamesIt) {
  const std::string src = run(fig12(0.5), "src");
  auto message = [&](const core::Scene& target) -> std::string {
    try {
      (void)io::handover_state(target, src);
    } catch (const core::SceneError& e) {
      EXPECT_EQ(e.key(), "initial.from");
      return e.what();
    }
    ADD_FAILURE() << "accepted";
    return "";
  };
  EXPECT_NE(message(fig12(0.5, {{"particles.count", "2001"}})).find("2000 particles"), std::string::npos);
  EXPECT_NE(message(fig12(0.5, {{"seed", "99"}})).find("wall particles differ"), std::string::npos);
  EXPECT_NE(message(fig12(0.5, {{"particles.solid_fraction", "0.58"}})).find("box edge"),
            std::string::npos);
  EXPECT_THROW((void)io::handover_state(fig12(0.5), (dir_ / "none.h5").string()), core::SceneError);
}

TEST_F(Handover, AStateInsideAWallParticleIsRefusedNamingThePair) {
  const std::string src = run(fig12(2.0), "src");
  // The same state with its clock set back to 0: the walls' shift of t* = 2 is lost, so grains
  // that touched a wall particle now overlap the particle's earlier position.
  io::CheckpointData ck = io::read_checkpoint(src);
  ck.state.time = 0.0;
  const std::string moved = (dir_ / "moved.h5").string();
  io::write_checkpoint(moved, ck);
  try {
    (void)io::handover_state(fig12(1.0), moved);
    FAIL() << "accepted";
  } catch (const core::SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("overlaps wall particle"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace granular::compare
