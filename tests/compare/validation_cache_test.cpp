/// Tier: unit (tiny simulations of 64 spheres, ~1 s in all). Cache and resume behaviour of
/// `granular validate` (compare/validation/runner.hpp): cases sharing a scene share one run,
/// finished cases and runs are not repeated, an edited case is re-evaluated without re-running,
/// a new code version invalidates everything, and an interrupted suite continues with what is
/// missing. Fixed seed (11) in the scene below.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "compare/validation/runner.hpp"

namespace granular::compare::validation {
namespace {

namespace fs = std::filesystem;

std::string scene(double phi) {
  std::ostringstream s;
  s << R"(
[scene]
version = 1
seed = 11
[scene.particles]
count = 64
diameter = "1 mm"
density = "2500 kg/m^3"
solid_fraction = )" << phi << R"(
[scene.collision]
restitution = "constant"
e = 0.9
[scene.boundary]
type = "lees_edwards"
shear_rate = "1 1/s"
[scene.initial]
melt_collisions_per_particle = 2
[scene.run]
equilibration_strain = 1
duration_strain = 4
[scene.output]
sample_interval_strain = 0.1
)";
  return s.str();
}

std::string case_text(const std::string& observable, double phi, const std::string& reference,
                      const std::string& tolerance) {
  return "version = 1\ndescription = \"cache test\"\nsuite = \"quick\"\n" + scene(phi) +
         "\n[measure]\nobservable = \"" + observable + "\"\n\n[reference]\n" + reference +
         "\n\n[tolerance]\n" + tolerance + "\nreason = \"test\"\n";
}

class ValidationCache : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests of this fixture in parallel.
    root_ = fs::temp_directory_path() /
            (std::string("granular_validation_cache_test_") +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "cases");
    write("a", case_text("T_star", 0.2, "type = \"published\"\nvalue = 1.0\nsource = \"t\"", "kind = \"abs\"\nvalue = 100"));
    write("b", case_text("Q6_sqrtNb", 0.2, "type = \"published\"\nvalue = 1.0\nsource = \"t\"", "kind = \"abs\"\nvalue = 100"));
    write("c", case_text("T_star", 0.2, "type = \"case\"\ncase = \"a\"", "kind = \"abs\"\nvalue = 100"));
    write("d", case_text("T_star", 0.3, "type = \"published\"\nvalue = 1.0\nsource = \"t\"", "kind = \"abs\"\nvalue = 100"));
  }
  void TearDown() override { fs::remove_all(root_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(root_ / "cases" / (name + ".toml")) << text;
  }
  SuiteResult run(const std::string& version = "v1") {
    SuiteOptions o;
    o.case_dir = (root_ / "cases").string();
    o.out_dir = (root_ / "out").string();
    o.suite = "quick";
    o.code_version = version;
    o.progress_interval_s = 1e9;
    std::ostringstream log;
    return run_suite(o, log);
  }
  static const CaseResult& find(const SuiteResult& r, const std::string& name) {
    for (const auto& c : r.cases)
      if (c.name == name) return c;
    throw std::runtime_error("no case " + name);
  }
  fs::path root_;
};

TEST_F(ValidationCache, SharedRunsCachedCasesAndResume) {
  // First pass: a, b, c share one scene (phi = 0.2), d has its own: 2 runs.
  SuiteResult r1 = run();
  EXPECT_EQ(r1.runs_total, 2);
  EXPECT_EQ(r1.runs_executed, 2);
  ASSERT_EQ(r1.cases.size(), 4u);
  for (const auto& c : r1.cases) {
    EXPECT_EQ(c.status, "PASS") << c.name << ": " << c.note;
    EXPECT_FALSE(c.cached);
  }
  EXPECT_EQ(find(r1, "a").run, find(r1, "b").run);
  EXPECT_NE(find(r1, "a").run, find(r1, "d").run);
  // c measures T* of the same run as a, so the reference equals the measurement exactly.
  EXPECT_EQ(find(r1, "c").reference.value, find(r1, "a").measured.value);
  EXPECT_TRUE(fs::exists(root_ / "out" / "runs" / (find(r1, "a").run + ".json")));
  EXPECT_TRUE(fs::exists(root_ / "out" / "cases" / "b.json"));

  // Second pass: nothing to do.
  SuiteResult r2 = run();
  EXPECT_EQ(r2.runs_executed, 0);
  for (const auto& c : r2.cases) {
    EXPECT_TRUE(c.cached) << c.name;
    EXPECT_EQ(c.measured.value, find(r1, c.name).measured.value);
  }

  // Editing a case (its tolerance) re-evaluates it from the stored run record.
  write("b", case_text("Q6_sqrtNb", 0.2, "type = \"published\"\nvalue = 1.0\nsource = \"t\"", "kind = \"abs\"\nvalue = 1e-9"));
  SuiteResult r3 = run();
  EXPECT_EQ(r3.runs_executed, 0);
  EXPECT_FALSE(find(r3, "b").cached);
  EXPECT_EQ(find(r3, "b").status, "FAIL");  // Q6 sqrt(N_b) is not 1 to 1e-9
  EXPECT_TRUE(find(r3, "a").cached);

  // An interrupted suite: d's run never finished (no run record, no case result).
  fs::remove(root_ / "out" / "runs" / (find(r1, "d").run + ".json"));
  fs::remove(root_ / "out" / "cases" / "d.json");
  SuiteResult r4 = run();
  EXPECT_EQ(r4.runs_executed, 1);
  EXPECT_TRUE(find(r4, "a").cached);
  EXPECT_FALSE(find(r4, "d").cached);
  // Same seed, same code: the rerun reproduces the first measurement bit for bit.
  EXPECT_EQ(find(r4, "d").measured.value, find(r1, "d").measured.value);

  // A damaged case result is recomputed, not trusted.
  std::ofstream(root_ / "out" / "cases" / "a.json") << "{ not json";
  SuiteResult r5 = run();
  EXPECT_EQ(r5.runs_executed, 0);
  EXPECT_FALSE(find(r5, "a").cached);
  EXPECT_EQ(find(r5, "a").status, "PASS");

  // A new code version invalidates runs and cases.
  SuiteResult r6 = run("v2");
  EXPECT_EQ(r6.runs_executed, 2);
  for (const auto& c : r6.cases) EXPECT_FALSE(c.cached) << c.name;
  EXPECT_NE(find(r6, "a").run, find(r1, "a").run);
}

/// A cooling gas in a periodic box (no shear: its state can be handed over), restitution e.
std::string cooling_case(double e, const std::string& extra, int count = 64) {
  std::ostringstream s;
  s << "version = 1\ndescription = \"chain test\"\nsuite = \"quick\"\n" << extra << R"(
[scene]
version = 1
seed = 5
[scene.particles]
count = )" << count << R"(
diameter = "1 mm"
density = "2500 kg/m^3"
solid_fraction = 0.2
[scene.collision]
restitution = "constant"
e = )" << e << R"(
[scene.boundary]
type = "periodic"
[scene.initial]
melt_collisions_per_particle = 2
velocity = "maxwell"
temperature = "1e-4 m^2/s^2"
[scene.run]
duration = "0.5 s"
[scene.output]
sample_interval = "0.01 s"
[measure]
observable = "T_star"
[reference]
type = "published"
value = 1.0
source = "t"
[tolerance]
kind = "abs"
value = 100
reason = "test"
)";
  return s.str();
}

TEST_F(ValidationCache, AChainedRunStartsFromItsSourceAndFollowsItsChanges) {
  const fs::path dir = root_ / "chain";
  fs::create_directories(dir);
  auto put = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / (name + ".toml")) << text;
  };
  put("src", cooling_case(0.9, ""));
  put("next", cooling_case(0.9, "start_from = \"src\"\n"));
  SuiteOptions o;
  o.case_dir = dir.string();
  o.out_dir = (root_ / "chain_out").string();
  o.suite = "quick";
  o.code_version = "v1";
  o.progress_interval_s = 1e9;
  std::ostringstream log;
  const SuiteResult r1 = run_suite(o, log);
  ASSERT_EQ(r1.cases.size(), 2u);
  for (const auto& c : r1.cases) ASSERT_EQ(c.status, "PASS") << c.name << ": " << c.note;
  EXPECT_EQ(r1.runs_executed, 2);
  // The source run keeps its final state. The follower is the same scene, so from a fresh start
  // it would repeat the source exactly; it continues the source's cooling instead (Haff's law),
  // so its mean temperature lies below the source's.
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "runs" / find(r1, "src").run / "checkpoint.h5"));
  EXPECT_LT(find(r1, "next").measured.value, find(r1, "src").measured.value);
  // Nothing to redo; a changed source changes the follower's run too.
  EXPECT_EQ(run_suite(o, log).runs_executed, 0);
  put("src", cooling_case(0.8, ""));
  const SuiteResult r3 = run_suite(o, log);
  EXPECT_EQ(r3.runs_executed, 2);
  EXPECT_NE(find(r3, "next").run, find(r1, "next").run);
  // A source whose state is gone is simulated again before its follower.
  fs::remove_all(fs::path(o.out_dir) / "runs" / find(r3, "src").run);
  fs::remove(fs::path(o.out_dir) / "cases" / "next.json");
  fs::remove(fs::path(o.out_dir) / "runs" / (find(r3, "next").run + ".json"));
  const SuiteResult r4 = run_suite(o, log);
  EXPECT_EQ(r4.runs_executed, 2);
  EXPECT_EQ(find(r4, "next").measured.value, find(r3, "next").measured.value);  // bit for bit

  // A follower that cannot take its source's state (another N) fails naming the mismatch, and
  // the follower of that follower fails because its source did.
  put("mid", cooling_case(0.9, "start_from = \"src\"\n", 65));
  put("last", cooling_case(0.9, "start_from = \"mid\"\n"));
  const SuiteResult r5 = run_suite(o, log);
  EXPECT_EQ(find(r5, "mid").status, "ERROR");
  EXPECT_NE(find(r5, "mid").note.find("initial.from"), std::string::npos) << find(r5, "mid").note;
  EXPECT_EQ(find(r5, "last").status, "ERROR");
  EXPECT_NE(find(r5, "last").note.find("starts from"), std::string::npos) << find(r5, "last").note;
}

TEST_F(ValidationCache, UnknownOnlyNameAndBadCaseFileFailBeforeAnythingRuns) {
  SuiteOptions o;
  o.case_dir = (root_ / "cases").string();
  o.out_dir = (root_ / "out").string();
  o.only = {"zzz"};
  std::ostringstream log;
  EXPECT_THROW(run_suite(o, log), std::invalid_argument);
  write("e", "version = 1\n");
  o.only = {};
  EXPECT_THROW(run_suite(o, log), CaseFileError);
  EXPECT_FALSE(fs::exists(root_ / "out" / "runs") && !fs::is_empty(root_ / "out" / "runs"));
}

}  // namespace
}  // namespace granular::compare::validation
