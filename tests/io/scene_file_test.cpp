/// Tier: unit. Scene files: units, overrides, round trip, and clear errors for bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "sim/core/error.hpp"
#include "sim/io/scene_file.hpp"

namespace granular {
namespace {

std::string default_scene_text() {
  std::ifstream f(std::string(GRANULAR_SOURCE_DIR) + "/data/scenes/default.toml");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Expects a SceneError whose message names `key` and contains `fragment`.
void expect_scene_error(const std::vector<io::Override>& ov, const std::string& key,
                        const std::string& fragment) {
  try {
    io::parse_scene(default_scene_text(), ov);
    FAIL() << "no error for " << key;
  } catch (const core::SceneError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(SceneFile, DefaultSceneParsesWithSiUnits) {
  const core::Scene s = io::parse_scene(default_scene_text());
  EXPECT_EQ(s.particles.count, 10000);
  EXPECT_DOUBLE_EQ(s.particles.diameter, 4.8e-3);
  EXPECT_DOUBLE_EQ(s.shear_rate(), 2.0);
  const auto& r = std::get<core::ImpactVelocityRestitution>(s.restitution);
  EXPECT_DOUBLE_EQ(r.e0, 0.93);
  EXPECT_DOUBLE_EQ(r.v0, 0.5);
  EXPECT_DOUBLE_EQ(s.run.duration, 100.0 / 2.0);  // duration_strain / gamma_dot
  // m = rho pi sigma^3 / 6
  EXPECT_NEAR(s.particles.mass, 2500.0 * 3.141592653589793 * std::pow(4.8e-3, 3) / 6.0, 1e-18);
}

TEST(SceneFile, OverridesApplyAndTheResolvedTextRoundTrips) {
  const core::Scene s = io::parse_scene(
      default_scene_text(), {io::parse_override("particles.solid_fraction=0.3"),
                             io::parse_override("collision.V0=\"50 cm/s\""),
                             io::parse_override("seed=7")});
  EXPECT_DOUBLE_EQ(s.particles.solid_fraction, 0.3);
  EXPECT_DOUBLE_EQ(std::get<core::ImpactVelocityRestitution>(s.restitution).v0, 0.5);
  EXPECT_EQ(s.seed, 7u);
  const core::Scene again = io::parse_scene(s.source_text);
  EXPECT_EQ(again.source_text, s.source_text);
  EXPECT_DOUBLE_EQ(again.particles.solid_fraction, 0.3);
}

TEST(SceneFile, BadInputNamesKeyValueAndRange) {
  expect_scene_error({{"particles.colour", "1"}}, "particles.colour", "unknown key");
  expect_scene_error({{"particles.diameter", "4.8"}}, "particles.diameter", "needs a unit");
  expect_scene_error({{"particles.diameter", "\"4.8 s\""}}, "particles.diameter",
                     "not a length unit");
  expect_scene_error({{"particles.count", "-5"}}, "particles.count", ">= 2");
  expect_scene_error({{"collision.e0", "1.2"}}, "collision.e0", "[0, 1]");
  expect_scene_error({{"collision.restitution", "\"constant\""}, {"collision.e", "-0.1"}},
                     "collision.e", "[0, 1]");
  // The FCC-melt placement cannot reach phi = 0.74 with vacancies: names its own limit.
  expect_scene_error({{"particles.solid_fraction", "0.73"}}, "particles.solid_fraction",
                     "reaches at most");
  expect_scene_error({{"initial.placement", "\"random\""}}, "particles.solid_fraction",
                     "random sequential addition");
  expect_scene_error({{"boundary.type", "\"wall\""}}, "boundary.type", "allowed values");
  expect_scene_error({{"version", "2"}}, "version", "version = 1");
}

TEST(SceneFile, NonFiniteAndOverflowingValuesNameKeyAndRange) {
  // Each of these used to pass validation and give a wrong result, wrap around or never end.
  expect_scene_error({{"initial.noise", "inf"}}, "initial.noise", "allowed range [0, 10]");
  expect_scene_error({{"initial.noise", "1e9"}}, "initial.noise", "allowed range [0, 10]");
  expect_scene_error({{"initial.noise", "nan"}}, "initial.noise", "allowed range");
  expect_scene_error({{"initial.melt_collisions_per_particle", "inf"}},
                     "initial.melt_collisions_per_particle", "allowed range [0, 10000]");
  expect_scene_error({{"initial.melt_collisions_per_particle", "1e9"}},
                     "initial.melt_collisions_per_particle", "allowed range [0, 10000]");
  expect_scene_error({{"output.sample_interval_strain", "inf"}}, "output.sample_interval_strain",
                     "allowed range");
  expect_scene_error({{"output.sample_interval_strain", "1e-300"}},
                     "output.sample_interval_strain", "allowed range");
  expect_scene_error({{"output.sample_interval_strain", "200"}}, "output.sample_interval_strain",
                     "no production sample");
  expect_scene_error({{"output.snapshot_interval_strain", "inf"}},
                     "output.snapshot_interval_strain", "allowed range");
  expect_scene_error({{"output.blocks", "4294967298"}}, "output.blocks", "allowed range [2, 10000]");
  expect_scene_error({{"version", "4294967297"}}, "version", "version = 1");
  expect_scene_error({{"run.duration_strain", "inf"}}, "run.duration_strain", "allowed range");
  expect_scene_error({{"run.equilibration_strain", "inf"}}, "run.equilibration_strain",
                     "allowed range");
  expect_scene_error({{"run.duration_strain", "nan"}}, "run.duration_strain", "allowed range");
  expect_scene_error({{"run.collisions_per_particle", "inf"}}, "run.collisions_per_particle",
                     "allowed range");
  // Dimensional strings: inf, nan and overflow are not numbers; 1e300 s is out of range.
  expect_scene_error({{"particles.diameter", "\"inf mm\""}}, "particles.diameter", "finite");
  expect_scene_error({{"particles.diameter", "\"nan mm\""}}, "particles.diameter", "finite");
  expect_scene_error({{"collision.V0", "\"1e400 m/s\""}}, "collision.V0", "finite");
  expect_scene_error({{"collision.tc", "\"1e300 s\""}}, "collision.tc", "allowed range");
  expect_scene_error({{"output.progress_interval", "\"1e300 s\""}}, "output.progress_interval",
                     "allowed range");
  expect_scene_error({{"particles.solid_fraction", "1e-300"}}, "particles.solid_fraction",
                     "allowed range");
  expect_scene_error({{"particles.box_aspect", "[1, 1, inf]"}}, "particles.box_aspect", "finite");
  expect_scene_error({{"particles.kappa", "nan"}}, "particles.kappa", "allowed range");
  expect_scene_error({{"dem.threads", "4294967297"}}, "dem.threads", "allowed range [1, 1024]");
  // A duration in seconds is bounded in time units (1/shear_rate = 0.5 s here).
  core::Scene ok = io::parse_scene(default_scene_text(), {{"run.duration_strain", "1e6"}});
  EXPECT_DOUBLE_EQ(ok.run.duration, 5e5);
  expect_scene_error({{"run.duration_strain", "1.1e6"}}, "run.duration_strain", "allowed range");
}

TEST(SceneFile, ErrorsNameTheRootCauseKey) {
  // A missing or negative shear rate is the boundary's fault, not the *_strain durations'.
  std::string text = default_scene_text();
  const auto at = text.find("shear_rate = \"2 1/s\"");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find('\n', at) - at);
  try {
    io::parse_scene(text);
    FAIL() << "no error without a shear rate";
  } catch (const core::SceneError& e) {
    EXPECT_EQ(e.key(), "boundary.shear_rate") << e.what();
    EXPECT_NE(std::string(e.what()).find("required"), std::string::npos) << e.what();
  }
  expect_scene_error({{"boundary.shear_rate", "\"-2 1/s\""}}, "boundary.shear_rate",
                     "allowed range");
  expect_scene_error({{"boundary.shear_rate", "0"}}, "boundary.shear_rate", "allowed range");
  // An absurd diameter is the diameter's fault, not the mass's (which derives from it).
  expect_scene_error({{"particles.diameter", "\"1e-30 mm\""}}, "particles.diameter",
                     "allowed range [1e-09 m, 1000 m]");
  expect_scene_error({{"particles.diameter", "\"1e30 m\""}}, "particles.diameter",
                     "allowed range [1e-09 m, 1000 m]");
  expect_scene_error({{"particles.density", "\"1e300 kg/m^3\""}}, "particles.density",
                     "allowed range");
}

TEST(SceneFile, StoppingRulesOtherThanDurationStayValid) {
  // run.duration = 0 means "no duration rule" when another rule stops the run.
  const core::Scene s = io::parse_scene(
      default_scene_text(), {{"run.duration_strain", "0"}, {"run.collisions_per_particle", "50"}});
  EXPECT_EQ(s.run.duration, 0.0);
  EXPECT_EQ(s.run.collisions_per_particle, 50.0);
  expect_scene_error({{"run.duration_strain", "0"}}, "run.duration", "give run.duration");
}

TEST(SceneFile, TomlSyntaxErrorsCarryLineNumbers) {
  try {
    io::parse_scene("version = 1\n[particles\ncount = 3\n", {}, "broken.toml");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.toml:2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace granular
