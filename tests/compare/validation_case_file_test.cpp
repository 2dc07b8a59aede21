/// Tier: unit. The validation case-file loader (compare/validation/case_file.hpp): a valid case,
/// every class of error (with the offending key in the message), and the shipped case files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "compare/validation/case_file.hpp"
#include "compare/validation/references.hpp"
#include "compare/validation/runner.hpp"

namespace granular::compare::validation {
namespace {

namespace fs = std::filesystem;

const std::string kScene = R"(
[scene]
version = 1
seed = 3
[scene.particles]
count = 64
diameter = "1 mm"
density = "2500 kg/m^3"
solid_fraction = 0.2
[scene.collision]
restitution = "constant"
e = 0.9
[scene.boundary]
type = "lees_edwards"
shear_rate = "1 1/s"
[scene.run]
duration_strain = 1
)";

std::string valid_case(const std::string& extra_top = "", const std::string& tolerance_extra = "") {
  return "version = 1\ndescription = \"test case\"\nsuite = \"quick\"\nfigure = \"2b\"\n" + extra_top +
         kScene + R"(
[set]
particles.solid_fraction = 0.25
run.equilibration_strain = 2

[measure]
observable = "T_star"

[reference]
type = "theory"
function = "T_star_gaussian_closure"
args = { g0 = "carnahan-starling" }

[tolerance]
kind = "rel"
value = 0.05
sigma = 2
reason = "because"
)" + tolerance_extra;
}

/// Parses and returns the error message ("" when it parses).
std::string error_of(const std::string& text) {
  try {
    parse_case(text, "/tmp/case_x.toml");
  } catch (const CaseFileError& e) {
    return e.what();
  }
  return "";
}

TEST(CaseFile, ValidCaseWithInlineSceneAndOverrides) {
  const ValidationCase c = parse_case(valid_case(), "/tmp/my_case.toml");
  EXPECT_EQ(c.name, "my_case");  // file stem
  EXPECT_EQ(c.suite, "quick");
  EXPECT_EQ(c.figure, "2b");
  EXPECT_EQ(c.observable, "T_star");
  EXPECT_EQ(c.scene.resolved.particles.count, 64);
  EXPECT_DOUBLE_EQ(c.scene.resolved.particles.solid_fraction, 0.25);  // override applied
  EXPECT_DOUBLE_EQ(c.scene.resolved.run.equilibration, 2.0);          // strain / (1 1/s)
  ASSERT_EQ(c.scene.overrides.size(), 2u);
  const auto& t = std::get<TheoryReference>(c.reference);
  EXPECT_EQ(t.function, "T_star_gaussian_closure");
  EXPECT_EQ(t.args.at("g0"), "carnahan-starling");
  EXPECT_EQ(c.tolerance.kind, ToleranceKind::kRel);
  EXPECT_DOUBLE_EQ(c.tolerance.sigma, 2.0);
  EXPECT_EQ(c.tolerance.reason, "because");
}

TEST(CaseFile, UnknownKeysAreErrorsNamingTheKey) {
  EXPECT_NE(error_of(valid_case("colour = \"red\"\n")).find("unknown key 'colour'"), std::string::npos);
  EXPECT_NE(error_of(valid_case("", "margin = 3\n")).find("'tolerance.margin'"), std::string::npos);
  std::string t = valid_case();
  t.replace(t.find("observable = \"T_star\""), 21, "observable = \"T_star\"\nwindow = 3");
  EXPECT_NE(error_of(t).find("measure.window"), std::string::npos);
  // Unknown keys inside the scene are reported by the scene parser, with the case file named.
  t = valid_case();
  t.replace(t.find("seed = 3"), 8, "seed = 3\nsped = 4");
  const std::string e = error_of(t);
  EXPECT_NE(e.find("/tmp/case_x.toml"), std::string::npos);
  EXPECT_NE(e.find("sped"), std::string::npos);
}

TEST(CaseFile, MissingOrInconsistentFieldsAreErrors) {
  std::string t = valid_case();
  t.replace(t.find("reason = \"because\""), 18, "");
  EXPECT_NE(error_of(t).find("tolerance.reason"), std::string::npos);
  t = valid_case();
  t.replace(t.find("kind = \"rel\""), 12, "kind = \"percent\"");
  EXPECT_NE(error_of(t).find("tolerance.kind"), std::string::npos);
  t = valid_case();
  t.replace(t.find("observable = \"T_star\""), 21, "observable = \"T_star_2\"");
  EXPECT_NE(error_of(t).find("measure.observable"), std::string::npos);
  // Both scene sources.
  EXPECT_NE(error_of(valid_case("scene_file = \"x.toml\"\n")).find("exactly one of scene_file"), std::string::npos);
  // Version.
  t = valid_case();
  t.replace(0, 11, "version = 2");
  EXPECT_NE(error_of(t).find("version"), std::string::npos);
  // Suite.
  t = valid_case();
  t.replace(t.find("suite = \"quick\""), 15, "suite = \"fast\"");
  EXPECT_NE(error_of(t).find("suite"), std::string::npos);
  // TOML syntax errors carry line and column.
  EXPECT_NE(error_of("version = = 1").find("/tmp/case_x.toml:1:"), std::string::npos);
}

TEST(CaseFile, ReferenceKindsAndTheirRules) {
  auto with_reference = [](const std::string& ref, const std::string& tol) {
    std::string t = valid_case();
    const auto a = t.find("[reference]");
    t = t.substr(0, a) + "[reference]\n" + ref + "\n[tolerance]\n" + tol + "\nreason = \"r\"\n";
    return t;
  };
  // Published value needs a source; value and range are exclusive; range goes with kind range.
  EXPECT_EQ(error_of(with_reference("type = \"published\"\nvalue = 0.059\nsource = \"paper\"", "kind = \"rel\"\nvalue = 0.3")), "");
  EXPECT_NE(error_of(with_reference("type = \"published\"\nvalue = 0.059", "kind = \"rel\"\nvalue = 0.3")).find("source"),
            std::string::npos);
  EXPECT_NE(error_of(with_reference("type = \"published\"\nvalue = 1\nrange = [1, 2]\nsource = \"p\"", "kind = \"range\"")).find("exactly one"),
            std::string::npos);
  EXPECT_EQ(error_of(with_reference("type = \"published\"\nrange = [1, 2.5]\nsource = \"p\"", "kind = \"range\"")), "");
  EXPECT_NE(error_of(with_reference("type = \"published\"\nrange = [1, 2.5]\nsource = \"p\"", "kind = \"rel\"\nvalue = 0.1")).find("range"),
            std::string::npos);
  EXPECT_NE(error_of(with_reference("type = \"published\"\nrange = [3, 2.5]\nsource = \"p\"", "kind = \"range\"")).find("low <= high"),
            std::string::npos);
  // A case cannot reference itself.
  EXPECT_NE(error_of(with_reference("type = \"case\"\ncase = \"case_x\"", "kind = \"below\"")).find("itself"),
            std::string::npos);
  EXPECT_EQ(error_of(with_reference("type = \"measured\"\nobservable = \"D_star_z\"", "kind = \"rel\"\nvalue = 0.15")), "");
  EXPECT_NE(error_of(with_reference("type = \"guess\"", "kind = \"rel\"\nvalue = 0.15")).find("reference.type"),
            std::string::npos);
  // free_time_alpha needs its fit window.
  std::string t = valid_case();
  t.replace(t.find("observable = \"T_star\""), 21, "observable = \"free_time_alpha\"");
  EXPECT_NE(error_of(t).find("tau_window"), std::string::npos);
}

TEST(CaseFile, ShippedCasesParseAndReferenceKnownFunctionsAndCases) {
  const std::string dir = std::string(GRANULAR_SOURCE_DIR) + "/data/validation";
  const std::vector<ValidationCase> all = load_cases(dir);
  ASSERT_FALSE(all.empty());
  std::set<std::string> names;
  std::size_t quick = 0;
  for (const auto& c : all) names.insert(c.name);
  for (const auto& c : all) {
    quick += c.suite == "quick";
    if (const auto* t = std::get_if<TheoryReference>(&c.reference)) {
      const auto& fn = theory_function_names();
      EXPECT_NE(std::find(fn.begin(), fn.end(), t->function), fn.end()) << c.name;
    }
    if (const auto* r = std::get_if<CaseReference>(&c.reference)) {
      EXPECT_TRUE(names.count(r->case_name)) << c.name << " -> " << r->case_name;
      // Referenced cases belong to the same suite, so a suite run never pulls in the other one.
      const auto it = std::find_if(all.begin(), all.end(), [&](const auto& o) { return o.name == r->case_name; });
      EXPECT_EQ(it->suite, c.suite) << c.name;
    }
    EXPECT_FALSE(c.tolerance.reason.empty()) << c.name;
  }
  EXPECT_GE(quick, 10u);
  // Selection: --only pulls in referenced cases.
  const auto sel = select_cases(all, "quick", {"q_const093_phi200_vs_ev"});
  ASSERT_EQ(sel.size(), 2u);
  EXPECT_THROW(select_cases(all, "quick", {"no_such_case"}), std::invalid_argument);
}

TEST(CaseFile, LoadCasesRejectsDuplicateNames) {
  const fs::path dir = fs::temp_directory_path() / "granular_case_dup_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "a.toml") << valid_case("name = \"same\"\n");
  std::ofstream(dir / "b.toml") << valid_case("name = \"same\"\n");
  try {
    load_cases(dir.string());
    FAIL() << "duplicate names accepted";
  } catch (const CaseFileError& e) {
    EXPECT_NE(std::string(e.what()).find("duplicate case name 'same'"), std::string::npos);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace granular::compare::validation
