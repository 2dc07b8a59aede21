/// Tier: regression. A run that is checkpointed and resumed continues bit for bit, and the
/// driver writes the files and keys the issue asks for.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <system_error>
#include <thread>

#include "compare/run_driver.hpp"
#include "sim/core/error.hpp"
#include "sim/core/interrupt.hpp"
#include "sim/io/atomic_file.hpp"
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

/// Runs restart_scene() into `dir` (emptied first): a, 4 strain units straight (checkpoint and
/// re-synchronisation at strain 2); b, stopped at strain 2. Returns the (quiet) options.
compare::RunOptions run_straight_and_stopped(const fs::path& dir) {
  fs::remove_all(dir);
  compare::RunOptions opt;
  opt.quiet = true;
  opt.out_dir = (dir / "a").string();
  compare::run_scene(restart_scene(4.0), opt);
  opt.out_dir = (dir / "b").string();
  compare::run_scene(restart_scene(2.0), opt);
  return opt;
}

TEST(Restart, ResumedRunContinuesBitForBit) {
  const fs::path dir = fs::temp_directory_path() / "granular_restart_test";
  compare::RunOptions opt = run_straight_and_stopped(dir);
  // C: resume B to strain 4.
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
  for (const char* key :
       {"n_particles", "solid_fraction", "events", "collisions", "events_per_second",
        "collisions_per_second", "wall_time_s", "T_star", "T_star_xx", "T_star_yy", "T_star_zz",
        "T_star_rot", "mean_free_time_star", "collision_rate_star", "P_star", "code_version",
        "scene"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j.contains("T_star_err") && j.contains("P_star_err"));
  EXPECT_TRUE(fs::exists(dir / "a" / "trajectory.h5"));
  fs::remove_all(dir);
}

// ---- interrupted runs ----------------------------------------------------------------------

/// A small sheared DEM packing (linear Kelvin + Mindlin friction), one thread.
core::Scene dem_restart_scene(double strain, const char* integrator) {
  core::Scene s = test::sheared_gas(200, 0.5, 91);
  s.engine = core::EngineKind::kDem;
  s.particles.diameter = 4.8e-3;
  s.particles.mass = 2500.0 * 3.14159265358979323846 * std::pow(4.8e-3, 3) / 6.0;
  s.boundary = core::LeesEdwards{20.0};
  s.dem.normal_model = "linear";
  s.dem.tangential_model = "mindlin";
  s.dem.mu = 0.4;
  s.dem.integrator = integrator;
  s.dem.rtol = 0.0;
  s.dem.threads = 1;
  s.run.duration = strain / 20.0;
  s.output.sample_interval = 0.05 / 20.0;
  s.output.checkpoint_interval = 0.0;
  s.output.progress_interval_s = 1e9;
  return s;
}

/// Raises a real signal (through the installed handler) at the first collision after time
/// `at_time`, or at a chosen sample.
class RaiseAt final : public core::Observer {
 public:
  RaiseAt(int signal, double at_time, std::int64_t at_sample)
      : signal_(signal), at_time_(at_time), at_sample_(at_sample) {}
  void on_collision(const core::CollisionRecord& c) override {
    if (at_time_ >= 0.0 && c.t > at_time_) {
      at_time_ = -1.0;
      std::raise(signal_);
    }
  }
  void on_sample(const core::Sample& /*s*/) override {
    if (++samples_ == at_sample_) std::raise(signal_);
  }

 private:
  int signal_;
  double at_time_;
  std::int64_t at_sample_, samples_ = 0;
};

/// The final checkpoints of two runs hold the same state, counters and accumulators, bit for
/// bit (wall times aside); with `engine_data` also the same engine data.
void expect_same_final_checkpoint(const fs::path& a_dir, const fs::path& b_dir,
                                  bool engine_data = true) {
  const io::CheckpointData a = io::read_checkpoint((a_dir / "checkpoint.h5").string());
  const io::CheckpointData b = io::read_checkpoint((b_dir / "checkpoint.h5").string());
  ASSERT_EQ(a.state.size(), b.state.size());
  EXPECT_EQ(a.state.time, b.state.time);
  for (std::size_t i = 0; i < a.state.size(); ++i) {
    ASSERT_EQ(a.state.x[i], b.state.x[i]) << "particle " << i;  // exact, not approximate
    ASSERT_EQ(a.state.v[i], b.state.v[i]) << "particle " << i;
    ASSERT_EQ(a.state.image[i], b.state.image[i]) << "particle " << i;
    if (!a.state.omega.empty()) {
      ASSERT_EQ(a.state.omega[i], b.state.omega[i]) << "particle " << i;
    }
  }
  EXPECT_EQ(a.counters.events, b.counters.events);
  EXPECT_EQ(a.counters.collisions, b.counters.collisions);
  if (engine_data) {
    EXPECT_EQ(a.extra.real, b.extra.real);
    EXPECT_EQ(a.extra.integer, b.extra.integer);
  }
  for (const auto& [k, v] : a.accumulators) {
    if (k == "driver.segments" || k.find("wall_time") != std::string::npos) continue;
    ASSERT_TRUE(b.accumulators.count(k)) << k;
    EXPECT_EQ(v, b.accumulators.at(k)) << k;
  }
}

/// Runs `scene` straight (a), and interrupted by `interrupter` then resumed (b), and compares.
template <class Interrupt>
void check_interrupt_and_resume(const core::Scene& scene, const std::string& name,
                                Interrupt&& interrupter) {
  const fs::path dir = fs::temp_directory_path() / ("granular_interrupt_" + name);
  fs::remove_all(dir);
  compare::install_interrupt_handler();
  compare::RunOptions opt;
  opt.quiet = true;
  opt.out_dir = (dir / "a").string();
  ASSERT_FALSE(compare::run_scene(scene, opt).interrupted);
  opt.out_dir = (dir / "b").string();
  const bool interrupted = interrupter(opt);
  core::clear_interrupt();
  ASSERT_TRUE(interrupted) << "the run was not interrupted";
  opt.resume_from = (dir / "b" / "checkpoint.h5").string();
  opt.observers.clear();
  ASSERT_FALSE(compare::run_scene(scene, opt).interrupted);
  expect_same_final_checkpoint(dir / "a", dir / "b");
  // The resumed segment has a trajectory file of its own; the first is kept.
  EXPECT_TRUE(fs::exists(dir / "b" / "trajectory.h5"));
  EXPECT_TRUE(fs::exists(dir / "b" / "trajectory_part2.h5"));
  fs::remove_all(dir);
}

struct SignalCase {
  int signal;
  const char* name;
};

void PrintTo(const SignalCase& c, std::ostream* os) { *os << c.name; }

class InterruptedRun : public ::testing::TestWithParam<SignalCase> {};

TEST_P(InterruptedRun, EdmdResumesBitForBitBetweenSamples) {
  core::Scene scene = restart_scene(20.0);
  scene.output.sample_interval = 0.5;  // dt* = 1: thousands of events per sample
  // A signal at t* = 7.3 falls between two samples: the engine stops at its next poll (every
  // 1024 events, about 0.2 t* here), before the sample at t* = 8.
  check_interrupt_and_resume(
      scene, std::string("edmd_mid_") + GetParam().name, [&](compare::RunOptions& opt) {
        RaiseAt raise(GetParam().signal, 7.3, -1);
        opt.observers = {&raise};
        const bool r = compare::run_scene(scene, opt).interrupted;
        // The checkpoint lies between two samples (dt* = 1).
        const double t = io::read_checkpoint(opt.out_dir + "/checkpoint.h5").state.time;
        EXPECT_GT(std::abs(t - std::round(t)), 1e-6) << t;
        return r;
      });
}

TEST_P(InterruptedRun, EdmdResumesBitForBitAtASample) {
  const core::Scene scene = restart_scene(4.0);
  check_interrupt_and_resume(scene, std::string("edmd_sample_") + GetParam().name,
                             [&](compare::RunOptions& opt) {
                               RaiseAt raise(GetParam().signal, -1.0, 17);
                               opt.observers = {&raise};
                               return compare::run_scene(scene, opt).interrupted;
                             });
}

TEST_P(InterruptedRun, BoundedEdmdUnderGravityResumesBitForBit) {
  // Walls, gravity, rough grains, the TC model and the wall-stress bins (their series and the
  // open bin are in the checkpoint and compared with the straight run's).
  core::Scene scene = restart_scene(12.0);
  core::Walls w;
  w.diameter = w.spacing = 1e-3;
  w.jitter_xy = w.jitter_z = 0.1e-3;
  // A fluidised gas (sigma gamma_dot^2 / g ~ 1): a bed at rest under shear can still collapse
  // with the TC model (README, known limitations), which is not what this test is about.
  w.top_velocity = 0.05;
  w.bottom_velocity = -0.05;
  scene.boundary = w;
  scene.body_force = core::UniformGravity{core::Vec3(0.0, 0.0, -0.02)};
  scene.tangential = core::RoughWalton{0.3, 0.2};
  scene.output.sample_interval = 0.0;  // automatic, in time units of the walls' shear rate
  scene.output.checkpoint_interval = 0.0;
  scene.collapse.tc = 0.01 * core::reduced_units(scene).time;
  check_interrupt_and_resume(
      scene, std::string("edmd_bounded_") + GetParam().name, [&](compare::RunOptions& opt) {
        RaiseAt raise(GetParam().signal, 2.3, -1);
        opt.observers = {&raise};
        return compare::run_scene(scene, opt).interrupted;
      });
}

TEST_P(InterruptedRun, DemVerletResumesBitForBit) {
  const core::Scene scene = dem_restart_scene(0.4, "verlet");
  check_interrupt_and_resume(scene, std::string("dem_verlet_") + GetParam().name,
                             [&](compare::RunOptions& opt) {
                               RaiseAt raise(GetParam().signal, -1.0, 3);
                               opt.observers = {&raise};
                               return compare::run_scene(scene, opt).interrupted;
                             });
}

TEST_P(InterruptedRun, DemDormandPrinceResumesBitForBit) {
  const core::Scene scene = dem_restart_scene(0.2, "dopri5");
  check_interrupt_and_resume(scene, std::string("dem_dopri_") + GetParam().name,
                             [&](compare::RunOptions& opt) {
                               RaiseAt raise(GetParam().signal, -1.0, 2);
                               opt.observers = {&raise};
                               return compare::run_scene(scene, opt).interrupted;
                             });
}

INSTANTIATE_TEST_SUITE_P(Signals, InterruptedRun,
                         ::testing::Values(SignalCase{SIGINT, "sigint"},
                                           SignalCase{SIGTERM, "sigterm"}),
                         [](const auto& info) { return std::string(info.param.name); });

/// A signal from another thread at an arbitrary moment (wherever it lands, mid-sample or at a
/// sample, the continuation is exact).
/// Tells another thread that the run loop has started (its first sample).
class Started final : public core::Observer {
 public:
  void on_sample(const core::Sample& /*s*/) override { started.store(true); }
  std::atomic<bool> started{false};
};

TEST(InterruptedRun, AsynchronousSignalAnywhere) {
  for (const bool dem : {false, true}) {
    const core::Scene scene = dem ? dem_restart_scene(0.4, "verlet") : restart_scene(40.0);
    check_interrupt_and_resume(scene, dem ? "async_dem" : "async_edmd",
                               [&](compare::RunOptions& opt) {
                                 Started started;
                                 opt.observers = {&started};
                                 std::thread t([&] {
                                   while (!started.started.load())
                                     std::this_thread::sleep_for(std::chrono::milliseconds(1));
                                   std::this_thread::sleep_for(std::chrono::milliseconds(30));
                                   std::raise(SIGTERM);
                                 });
                                 const bool r = compare::run_scene(scene, opt).interrupted;
                                 t.join();
                                 return r;
                               });
  }
}

/// Checkpoints do not perturb the run: with and without periodic checkpoints, the same final
/// state (a checkpoint is written, never re-synchronised).
TEST(Restart, CheckpointCadenceDoesNotChangeTheTrajectory) {
  const fs::path dir = fs::temp_directory_path() / "granular_restart_cadence";
  fs::remove_all(dir);
  compare::RunOptions opt;
  opt.quiet = true;
  core::Scene s = restart_scene(4.0);
  opt.out_dir = (dir / "a").string();
  compare::run_scene(s, opt);
  s.output.checkpoint_interval = 0.0;
  opt.out_dir = (dir / "b").string();
  compare::run_scene(s, opt);
  const io::CheckpointData a = io::read_checkpoint((dir / "a" / "checkpoint.h5").string());
  const io::CheckpointData b = io::read_checkpoint((dir / "b" / "checkpoint.h5").string());
  for (std::size_t i = 0; i < a.state.size(); ++i) ASSERT_EQ(a.state.x[i], b.state.x[i]) << i;
  fs::remove_all(dir);
}

// ---- what a resume may and may not do --------------------------------------------------------

TEST(Resume, RefusesKeysThatFixThePhysics) {
  EXPECT_NO_THROW(compare::check_resume_overrides(
      {{"run.duration_strain", "800"}, {"output.sample_interval_strain", "0.5"}}));
  for (const char* key :
       {"particles.count", "particles.diameter", "boundary.shear_rate", "seed", "collision.e0"}) {
    try {
      compare::check_resume_overrides({{key, "1"}});
      ADD_FAILURE() << key << " was accepted";
    } catch (const core::SceneError& e) {
      EXPECT_EQ(e.key(), key);
      EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
    }
  }
}

TEST(Resume, RefusesARunThatEndsBeforeTheCheckpoint) {
  const fs::path dir = fs::temp_directory_path() / "granular_resume_short";
  fs::remove_all(dir);
  compare::RunOptions opt;
  opt.quiet = true;
  opt.out_dir = (dir / "a").string();
  compare::run_scene(restart_scene(2.0), opt);
  opt.resume_from = (dir / "a" / "checkpoint.h5").string();
  try {
    compare::run_scene(restart_scene(1.0), opt);
    ADD_FAILURE() << "a run ending at strain 1 resumed a checkpoint at strain 2";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint"), std::string::npos) << e.what();
  }
  // Nothing was touched: still one trajectory, the old checkpoint.
  EXPECT_FALSE(fs::exists(dir / "a" / "trajectory_part2.h5"));
  fs::remove_all(dir);
}

TEST(Resume, SegmentsAreNumberedAndCountersCoverTheWholeRun) {
  const fs::path dir = fs::temp_directory_path() / "granular_resume_segments";
  fs::remove_all(dir);
  compare::RunOptions opt;
  opt.quiet = true;
  opt.out_dir = (dir / "a").string();
  compare::run_scene(restart_scene(4.0), opt);
  const auto whole = nlohmann::json::parse(std::ifstream(dir / "a" / "summary.json"));
  opt.out_dir = (dir / "b").string();
  compare::run_scene(restart_scene(2.0), opt);
  opt.resume_from = (dir / "b" / "checkpoint.h5").string();
  compare::run_scene(restart_scene(3.0), opt);
  compare::run_scene(restart_scene(4.0), opt);
  for (const char* f : {"trajectory.h5", "trajectory_part2.h5", "trajectory_part3.h5"})
    EXPECT_TRUE(fs::exists(dir / "b" / f)) << f;
  const auto last = nlohmann::json::parse(std::ifstream(dir / "b" / "summary.json"));
  EXPECT_EQ(last["segments"], 3);
  EXPECT_EQ(last["events"], whole["events"]);
  EXPECT_EQ(last["collisions"], whole["collisions"]);
  EXPECT_EQ(last["T_star"], whole["T_star"]);
  EXPECT_LT(last["segment_events"].get<double>(), last["events"].get<double>());
  EXPECT_GT(last["wall_time_s"].get<double>(), last["segment_wall_time_s"].get<double>());
  fs::remove_all(dir);
}

TEST(OutputDirectory, RefusesANonEmptyDirectoryUnlessForced) {
  const fs::path dir = fs::temp_directory_path() / "granular_out_nonempty";
  fs::remove_all(dir);
  compare::RunOptions opt;
  opt.quiet = true;
  opt.out_dir = dir.string();
  compare::run_scene(restart_scene(0.5), opt);
  const auto before = fs::last_write_time(dir / "summary.json");
  try {
    compare::run_scene(restart_scene(0.5), opt);
    ADD_FAILURE() << "a second run into the same directory was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  EXPECT_EQ(fs::last_write_time(dir / "summary.json"), before);
  opt.force = true;
  EXPECT_NO_THROW(compare::run_scene(restart_scene(0.5), opt));
  // A stale temporary file of a killed run is removed, and does not count as content.
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "checkpoint.h5.tmp") << "partial";
  opt.force = false;
  EXPECT_NO_THROW(compare::run_scene(restart_scene(0.5), opt));
  EXPECT_FALSE(fs::exists(dir / "checkpoint.h5.tmp"));
  fs::remove_all(dir);
}

TEST(Memory, RefusesASceneThatCannotFit) {
  core::Scene s = restart_scene(1.0);
  s.particles.count = 100'000'000'000;
  EXPECT_GT(compare::estimate_run_memory(s), compare::available_memory());
  try {
    compare::run_scene(s, compare::RunOptions{});
    ADD_FAILURE() << "1e11 particles were accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("GiB"), std::string::npos) << e.what();
  }
  // The estimate is an upper bound of what an engine really holds (N = 500).
  const core::Scene small = restart_scene(1.0);
  const auto engine = compare::make_engine(small);
  EXPECT_GT(compare::estimate_run_memory(small), engine->memory_bytes());
}

// A checkpoint in the older layout (the stored states and the label table whole, as edmd.hot
// and edmd.labels, and no cell layout edmd.rows) resumes the same trajectory: the parts are
// joined, and a fresh cell layout keeps the order inside the rows, which is all the trajectory
// depends on.
TEST(Restart, AnOlderCheckpointLayoutResumesTheSameTrajectory) {
  const fs::path dir = fs::temp_directory_path() / "granular_restart_old_layout";
  compare::RunOptions opt = run_straight_and_stopped(dir);
  io::CheckpointData ck = io::read_checkpoint((dir / "b" / "checkpoint.h5").string());
  auto& in = ck.extra.integer;
  ASSERT_EQ(in.count("edmd.rows"), 1u);
  ASSERT_EQ(in.count("edmd.labels"), 0u);
  const std::size_t n = ck.state.size();
  std::vector<std::int64_t> table(11 * n);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t c = 0; c < 2; ++c) table[11 * k + c] = in.at("edmd.label_ids")[2 * k + c];
    for (std::size_t c = 0; c < 3; ++c) {
      table[11 * k + 2 + c] = in.at("edmd.label_cells")[3 * k + c];
      table[11 * k + 5 + c] = in.at("edmd.label_images")[3 * k + c];
      table[11 * k + 8 + c] = in.at("edmd.label_counts")[3 * k + c];
    }
  }
  for (const char* part :
       {"edmd.label_ids", "edmd.label_cells", "edmd.label_images", "edmd.label_counts", "edmd.rows"})
    in.erase(part);
  in["edmd.labels"] = table;
  auto& re = ck.extra.real;
  std::vector<double> hot(7 * n);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t d = 0; d < 3; ++d) {
      hot[7 * k + d] = re.at("edmd.hot_x")[3 * k + d];
      hot[7 * k + 3 + d] = re.at("edmd.hot_v")[3 * k + d];
    }
    hot[7 * k + 6] = re.at("edmd.hot_t")[k];
  }
  for (const char* part : {"edmd.hot_x", "edmd.hot_v", "edmd.hot_t"}) re.erase(part);
  re["edmd.hot"] = hot;
  fs::create_directories(dir / "old");
  io::write_checkpoint((dir / "old" / "checkpoint.h5").string(), ck);
  opt.out_dir = (dir / "c").string();
  opt.resume_from = (dir / "old" / "checkpoint.h5").string();
  compare::run_scene(restart_scene(4.0), opt);
  // The engine data may differ: the fresh cell layout gives other slot indices.
  expect_same_final_checkpoint(dir / "a", dir / "c", /*engine_data=*/false);
  fs::remove_all(dir);
}

/// A checkpoint whose state or accumulators are invalid is refused on --resume, with a message
/// naming what is wrong (each case used to resume with exit 0).
TEST(Resume, RefusesInvalidCheckpointContents) {
  const fs::path dir = fs::temp_directory_path() / "granular_resume_invalid";
  fs::remove_all(dir);
  compare::RunOptions opt;
  opt.quiet = true;
  opt.out_dir = (dir / "a").string();
  compare::run_scene(restart_scene(2.0), opt);
  const std::string good = (dir / "a" / "checkpoint.h5").string();
  struct Case {
    const char* name;
    std::function<void(io::CheckpointData&)> spoil;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"nan_position", [](io::CheckpointData& c) { c.state.x[7][1] = std::nan(""); }, "finite"},
      {"outside_box", [](io::CheckpointData& c) { c.state.x[3][0] = 2.0 * c.state.box.length[0]; },
       "particle 3"},
      {"overlap",
       [](io::CheckpointData& c) { c.state.x[5] = c.state.x[4] + core::Vec3(0.5, 0, 0); },
       "overlap"},
      {"species", [](io::CheckpointData& c) { c.state.species[2] = 7; }, "species"},
      {"short_accumulator", [](io::CheckpointData& c) { c.accumulators["basic.T"].pop_back(); },
       "basic.T"},
      {"foreign_engine_data", [](io::CheckpointData& c) { c.extra.real["edmd.hot_v"][0] += 1e-3; },
       "disagree"},
      {"foreign_image", [](io::CheckpointData& c) { c.state.image[3][1] += 1; }, "disagree"},
      {"foreign_le_shift", [](io::CheckpointData& c) { c.state.le_shift_x[6] += 1.0; },
       "disagree"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    io::CheckpointData ck = io::read_checkpoint(good);
    c.spoil(ck);
    const fs::path bad_dir = dir / c.name;
    fs::create_directories(bad_dir);
    io::write_checkpoint((bad_dir / "checkpoint.h5").string(), ck);
    compare::RunOptions r;
    r.quiet = true;
    r.out_dir = bad_dir.string();
    r.resume_from = (bad_dir / "checkpoint.h5").string();
    try {
      compare::run_scene(restart_scene(3.0), r);
      ADD_FAILURE() << "resumed";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

/// Arms the injected write failure when the run finishes: the next checked write, summary.json's,
/// fails as on a full disk.
class FailNextWrite final : public core::Observer {
 public:
  void on_finish(const core::Sample& /*s*/) override {
    io::detail::fail_nth_write_for_testing(1, ENOSPC);
  }
};

TEST(OutputFiles, AFailedSummaryWriteIsAnErrorAndLeavesNoFile) {
  const fs::path dir = fs::temp_directory_path() / "granular_summary_enospc";
  fs::remove_all(dir);
  FailNextWrite arm;
  compare::RunOptions opt;
  opt.quiet = true;
  opt.out_dir = dir.string();
  opt.observers = {&arm};
  try {
    compare::run_scene(restart_scene(0.5), opt);
    ADD_FAILURE() << "the failed write was not reported";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
    EXPECT_EQ(e.code().value(), ENOSPC) << e.what();
  }
  io::detail::fail_nth_write_for_testing(0, 0);
  EXPECT_FALSE(fs::exists(dir / "summary.json"));  // never an empty or partial file
  EXPECT_FALSE(fs::exists(dir / "summary.json.tmp"));
  EXPECT_TRUE(fs::exists(dir / "checkpoint.h5"));
  fs::remove_all(dir);
}

TEST(Resume, WarnsAboutACheckpointOfAnotherBuild) {
  const fs::path dir = fs::temp_directory_path() / "granular_resume_version";
  fs::remove_all(dir);
  compare::RunOptions opt;
  opt.quiet = true;
  opt.out_dir = dir.string();
  opt.code_version = "v-old";
  compare::run_scene(restart_scene(1.0), opt);
  opt.code_version = "v-new";
  opt.resume_from = (dir / "checkpoint.h5").string();
  ::testing::internal::CaptureStderr();
  compare::run_scene(restart_scene(2.0), opt);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("v-old"), std::string::npos) << err;
  EXPECT_NE(err.find("warning"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(Summary, NoProductionSampleGivesNoAverageRatherThanZero) {
  core::Scene s = restart_scene(1.0);
  s.run.equilibration = 10.0;  // the run stops on max_events long before production
  s.run.max_events = 2000;
  compare::RunOptions opt;
  opt.quiet = true;
  ::testing::internal::CaptureStderr();
  const auto j = nlohmann::json::parse(compare::run_scene(s, opt).summary_json);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(j["T_star"].is_null()) << j["T_star"];
  EXPECT_TRUE(j["T_star_err"].is_null());
  EXPECT_TRUE(j["P_star"][0][1].is_null());
  EXPECT_NE(err.find("no averages"), std::string::npos) << err;
}

/// output.sample_interval may change on a resume: the new schedule starts after the checkpoint
/// (it used to count the old interval's samples in the new unit and jump in time).
TEST(Resume, ANewSampleIntervalStartsAfterTheCheckpoint) {
  const fs::path dir = fs::temp_directory_path() / "granular_resume_interval";
  fs::remove_all(dir);
  compare::RunOptions opt;
  opt.quiet = true;
  opt.out_dir = dir.string();
  // Samples of dt* = 0.1 up to t* = 2: 19 with an interval (the first has none).
  compare::run_scene(restart_scene(2.0), opt);
  core::Scene s = restart_scene(4.0);
  s.output.sample_interval = 0.25;  // dt* = 0.5: 4 more samples, at t* = 2.5, 3, 3.5, 4
  opt.resume_from = (dir / "checkpoint.h5").string();
  const auto j = nlohmann::json::parse(compare::run_scene(s, opt).summary_json);
  EXPECT_DOUBLE_EQ(j["time_star"].get<double>(), 4.0);
  EXPECT_EQ(j["samples"].get<int>(), 19 + 4);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace granular
