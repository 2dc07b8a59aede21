/// Tier: unit (no simulation). The one-process path of the run scheduler
/// (compare/distributed/task_farm.hpp) and the sweep planner (compare/sweep.hpp): every task runs
/// once, the longest first, a task waits for the one it starts from and fails with it, a throwing
/// task fails alone, a stop request leaves the rest unstarted, and claims are left while a task
/// runs and reported by the next invocation. The MPI path is tested against real ranks in
/// test_mpi_sweep.py.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "compare/distributed/task_farm.hpp"
#include "compare/sweep.hpp"
#include "sim/core/interrupt.hpp"

namespace granular::compare::distributed {
namespace {

namespace fs = std::filesystem;

std::string numbered(int i) {
  std::string id = "t";
  id += std::to_string(i);  // ("t" + to_string trips GCC 12's -Wrestrict false positive)
  return id;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("granular_farm_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(TaskFarm, RunsEveryTaskOnceLongestFirst) {
  const std::vector<FarmTask> tasks = {{"a", "a", 1.0, -1}, {"b", "b", 5.0, -1}, {"c", "c", 3.0, -1},
                                       {"d", "d", 3.0, -1}};
  std::vector<std::size_t> ran;
  std::vector<std::size_t> reported;
  FarmOptions opt;  // one thread: the start order is the execution order
  const auto out = run_farm(
      tasks,
      [&](std::size_t i, const Placement& where) -> std::optional<std::string> {
        EXPECT_EQ(where.rank, 0);
        EXPECT_EQ(where.size, 1);
        ran.push_back(i);
        return "result " + tasks[i].id;
      },
      [&](std::size_t i, const TaskOutcome& o) {
        EXPECT_EQ(o.status, TaskStatus::kDone);
        reported.push_back(i);
      },
      opt);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(ran, (std::vector<std::size_t>{1, 2, 3, 0}));  // by cost, ties by index
  EXPECT_EQ(reported, ran);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(out[i].status, TaskStatus::kDone);
    EXPECT_EQ(out[i].text, "result " + tasks[i].id);
    EXPECT_EQ(out[i].attempts, 1);
  }
}

TEST(TaskFarm, ThreadsRunTasksAtOnce) {
  std::vector<FarmTask> tasks;
  for (int i = 0; i < 8; ++i) tasks.push_back({numbered(i), "t", 1.0, -1});
  std::atomic<int> running{0}, most{0};
  FarmOptions opt;
  opt.threads = 3;
  const auto out = run_farm(
      tasks,
      [&](std::size_t, const Placement&) -> std::optional<std::string> {
        const int now = ++running;
        for (int m = most; m < now && !most.compare_exchange_weak(m, now);) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(30));
        --running;
        return "ok";
      },
      nullptr, opt);
  for (const auto& o : out) EXPECT_EQ(o.status, TaskStatus::kDone);
  EXPECT_EQ(most.load(), 3);  // 8 tasks of 30 ms on 3 threads: all three busy at some point
}

TEST(TaskFarm, FollowerWaitsForItsSourceAndFailsWithIt) {
  // 0 <- 1 (1 starts from 0's state), 2 <- 3 where 2 throws.
  const std::vector<FarmTask> tasks = {{"s", "source", 1.0, -1}, {"f", "follower", 9.0, 0},
                                       {"x", "broken", 1.0, -1}, {"y", "orphan", 9.0, 2}};
  std::mutex m;
  std::vector<std::size_t> ran;
  FarmOptions opt;
  opt.threads = 2;
  const auto out = run_farm(
      tasks,
      [&](std::size_t i, const Placement&) -> std::optional<std::string> {
        {
          std::lock_guard<std::mutex> lock(m);
          ran.push_back(i);
        }
        if (i == 2) throw std::runtime_error("no such scene key");
        return "ok";
      },
      nullptr, opt);
  EXPECT_EQ(out[0].status, TaskStatus::kDone);
  EXPECT_EQ(out[1].status, TaskStatus::kDone);
  EXPECT_EQ(out[2].status, TaskStatus::kFailed);
  EXPECT_EQ(out[2].text, "no such scene key");
  EXPECT_EQ(out[3].status, TaskStatus::kFailed);
  EXPECT_NE(out[3].text.find("broken"), std::string::npos) << out[3].text;
  ASSERT_EQ(ran.size(), 3u);  // the orphan never ran
  EXPECT_LT(std::find(ran.begin(), ran.end(), 0u), std::find(ran.begin(), ran.end(), 1u));
}

TEST(TaskFarm, StopRequestLeavesTheRestUnstarted) {
  std::vector<FarmTask> tasks;
  for (int i = 0; i < 5; ++i) tasks.push_back({numbered(i), "t", 5.0 - i, -1});
  FarmOptions opt;
  const auto out = run_farm(
      tasks,
      [&](std::size_t i, const Placement&) -> std::optional<std::string> {
        if (i == 1) {
          core::request_interrupt();  // as SIGINT would, during the second task
          return std::nullopt;        // the engine stopped early
        }
        return "ok";
      },
      nullptr, opt);
  core::clear_interrupt();
  EXPECT_EQ(out[0].status, TaskStatus::kDone);
  EXPECT_EQ(out[1].status, TaskStatus::kInterrupted);
  for (std::size_t i = 2; i < 5; ++i) EXPECT_EQ(out[i].status, TaskStatus::kNotRun) << i;
}

TEST(TaskFarm, ClaimsAreKeptWhileRunningAndReportedWhenLeftBehind) {
  const fs::path dir = scratch("claims");
  const std::vector<FarmTask> tasks = {{"p0", "point 0", 1.0, -1}, {"p1", "point 1", 1.0, -1}};
  // A claim left by a killed earlier invocation.
  std::ofstream(dir / "p1.claim") << R"({"id":"p1","rank":3,"ranks":4,"host":"node7","pid":4242,"started":"2026-01-01T00:00:00Z"})";
  std::vector<std::string> said;
  FarmOptions opt;
  opt.claim_dir = dir.string();
  opt.say = [&](const std::string& s) { said.push_back(s); };
  const auto out = run_farm(
      tasks,
      [&](std::size_t i, const Placement&) -> std::optional<std::string> {
        // While a task runs, its claim names this process.
        std::ifstream f(dir / (tasks[i].id + ".claim"));
        std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        EXPECT_NE(text.find("\"pid\":" + std::to_string(::getpid())), std::string::npos) << text;
        return "ok";
      },
      nullptr, opt);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_NE(said[0].find("point 1"), std::string::npos) << said[0];
  EXPECT_NE(said[0].find("node7"), std::string::npos) << said[0];
  EXPECT_NE(said[0].find("rank 3 of 4"), std::string::npos) << said[0];
  EXPECT_NE(said[0].find("pid 4242"), std::string::npos) << said[0];
  for (const auto& o : out) EXPECT_EQ(o.status, TaskStatus::kDone);
  EXPECT_FALSE(fs::exists(dir / "p0.claim"));  // recorded outcomes leave no claim
  EXPECT_FALSE(fs::exists(dir / "p1.claim"));
  fs::remove_all(dir);
}

TEST(TaskFarm, RefusesAnUnknownSource) {
  EXPECT_THROW(run_farm({{"a", "a", 1.0, 3}}, nullptr, nullptr, FarmOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace granular::compare::distributed

namespace granular::compare {
namespace {

TEST(SweepAxis, ValuesRangesAndBrackets) {
  SweepAxis a = parse_axis("particles.solid_fraction=0.2,0.3,0.4");
  EXPECT_EQ(a.key, "particles.solid_fraction");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0.2", "0.3", "0.4"}));
  a = parse_axis("collision.e=0.5:0.9:5");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0.5", "0.6", "0.7", "0.8", "0.9"}));
  a = parse_axis("x.list=[1,2],[3,4]");
  EXPECT_EQ(a.values, (std::vector<std::string>{"[1,2]", "[3,4]"}));
  a = parse_axis("boundary.shear_rate=\"1 1/s\",\"2,5 1/s\"");
  EXPECT_EQ(a.values.size(), 2u);
  EXPECT_THROW(parse_axis("novalues"), std::invalid_argument);
  EXPECT_THROW(parse_axis("k="), std::invalid_argument);
  EXPECT_THROW(parse_axis("k=1,,2"), std::invalid_argument);
  EXPECT_THROW(parse_axis("k=0:1:1"), std::invalid_argument);
}

TEST(SweepPlan, ProductWithTheLastAxisFastestAndErrorsNamingThePoint) {
  SweepOptions opt;
  opt.scene_path = std::string(GRANULAR_SOURCE_DIR) + "/data/scenes/default.toml";
  opt.sets = {{"particles.count", "300"}};
  opt.axes = {parse_axis("particles.solid_fraction=0.2,0.3"), parse_axis("seed=1,2,3")};
  const auto pts = plan_sweep(opt);
  ASSERT_EQ(pts.size(), 6u);
  EXPECT_EQ(pts[0].name, "000_solid_fraction=0.2_seed=1");
  EXPECT_EQ(pts[1].name, "001_solid_fraction=0.2_seed=2");
  EXPECT_EQ(pts[3].name, "003_solid_fraction=0.3_seed=1");
  EXPECT_DOUBLE_EQ(pts[4].scene.particles.solid_fraction, 0.3);
  EXPECT_EQ(pts[4].scene.seed, 2u);
  EXPECT_EQ(pts[4].scene.particles.count, 300u);
  for (std::size_t i = 1; i < pts.size(); ++i) EXPECT_NE(pts[i].key, pts[0].key);
  opt.axes = {parse_axis("particles.solid_fraction=0.2,0.9")};
  try {
    (void)plan_sweep(opt);
    FAIL() << "phi = 0.9 accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("001_solid_fraction=0.9"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("particles.solid_fraction"), std::string::npos) << e.what();
  }
  opt.axes = {parse_axis("seed=1,2"), parse_axis("seed=3,4")};
  EXPECT_THROW((void)plan_sweep(opt), std::invalid_argument);
}

}  // namespace
}  // namespace granular::compare
