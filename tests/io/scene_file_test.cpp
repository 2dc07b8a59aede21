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
  expect_scene_error({{"boundary.type", "\"walls\""}}, "boundary.type", "allowed values");
  expect_scene_error({{"version", "2"}}, "version", "version = 1");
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
