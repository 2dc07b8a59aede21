// Unit tests of `granular theory ...` (compare/cli/theory_command.cpp), driven through CLI11
// in-process: output text/JSON, and errors for bad input (main.cpp maps them to exit code 2).
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "compare/cli/commands.hpp"
#include "theory/mixing_series.hpp"
#include "theory/radial_distribution.hpp"
#include "theory/simple_shear.hpp"

namespace granular::cli {
namespace {

/// Runs `granular <args>` and returns what it printed on stdout.
std::string run(std::vector<std::string> args) {
  CLI::App app{"test"};
  app.require_subcommand(1);
  add_theory_command(app);
  args.insert(args.begin(), "granular");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  std::ostringstream captured;
  auto* old = std::cout.rdbuf(captured.rdbuf());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (...) {
    std::cout.rdbuf(old);
    throw;
  }
  std::cout.rdbuf(old);
  return captured.str();
}

TEST(TheoryCli, SingleValueIsPrintedBare) {
  const std::string out =
      run({"theory", "temperature", "--phi", "0.2", "--e", "0.93", "--model", "lsjc"});
  const double expected = theory::lsjc_temperature(
      0.2, 0.93, theory::RadialDistribution{theory::G0Model::carnahan_starling});
  EXPECT_NEAR(std::stod(out), expected, 1e-9 * expected);  // printed with 10 significant digits
}

TEST(TheoryCli, RangeGivesATableAndJsonIsParseable) {
  const std::string text = run({"theory", "temperature", "--phi", "0.1:0.55:0.05", "--e", "0.84"});
  EXPECT_NE(text.find("T*_gaussian"), std::string::npos);
  const auto j = nlohmann::json::parse(
      run({"theory", "stresses", "--phi", "0.1:0.55:0.05", "--e", "0.84", "--json"}));
  EXPECT_EQ(j["quantity"], "stresses");
  ASSERT_EQ(j["rows"].size(), 10u);  // 0.10, 0.15, ..., 0.55 inclusive
  EXPECT_NEAR(j["rows"][9]["phi"].get<double>(), 0.55, 1e-12);
  // THEORY.md §1.5, e = 0.84, phi = 0.2: mu = 0.343, P*_yy = 0.4939 (printed digits).
  EXPECT_NEAR(j["rows"][2]["mu"].get<double>(), 0.343, 5e-4);
  EXPECT_NEAR(j["rows"][2]["P*yy"].get<double>(), 0.4939, 5e-5);
}

TEST(TheoryCli, EveryQuantityRunsWithJson) {
  const std::vector<std::vector<std::string>> commands = {
      {"theory", "diffusion", "--phi", "0.56", "--e", "0.93", "--g0", "seed", "--T", "1.62",
       "--json"},
      {"theory", "mixture", "--phi", "0.3,0.4", "--e", "0.9", "--json"},
      {"theory", "mixing", "--D", "0.05", "--sigma-star", "0.034", "--t", "30", "--json"},
      {"theory", "drift-diffusion", "--cells", "40", "--times", "0,50", "--json"},
      {"theory", "contact", "--law", "kelvin", "--json"},
      {"theory", "contact", "--law", "damped-hertz", "--V", "2.19,5.5", "--wall", "--json"},
      {"theory", "cooling", "--t", "0:2:1", "--json"},
  };
  for (const auto& c : commands) {
    const auto j = nlohmann::json::parse(run(c));
    EXPECT_FALSE(j["rows"].empty()) << c[1];
    EXPECT_FALSE(j["equation"].get<std::string>().empty()) << c[1];
  }
  // The seed's anchor (THEORY.md §1.6): D_z* = 0.032 with T_z* = 1.62, g_c, phi = 0.56, e = 0.93.
  const auto d = nlohmann::json::parse(run(commands[0]));
  EXPECT_NEAR(d["rows"][0]["Dz*"].get<double>(), 0.032, 5e-4);
  // Paper glass values: t_c = 1.09e-4 s, e = 0.841 (closed form and ODE).
  const auto k = nlohmann::json::parse(run(commands[4]));
  EXPECT_NEAR(k["rows"][0]["t_c_closed"].get<double>(), 1.09e-4, 5e-7);
  EXPECT_NEAR(k["rows"][0]["e_ode"].get<double>(), 0.841, 5e-4);
}

TEST(TheoryCli, DriftDiffusionReadsProfileFiles) {
  const std::string path = ::testing::TempDir() + "theory_cli_profiles.txt";
  {
    std::ofstream f(path);
    f << "# z T D B U\n-15 1.0 0.5 0 0\n15 1.0 0.5 0 0\n";
  }
  const auto j = nlohmann::json::parse(
      run({"theory", "drift-diffusion", "--profiles", path, "--times", "0,1000", "--json"}));
  // Pure diffusion between walls: the profile is the no-flux Fickian series (sigma* = 1/30);
  // tolerance 1e-4 covers the O(h^2) discretisation at 200 cells (measured ~1e-6 at t* = 1000).
  const auto& rows = j["rows"];
  for (std::size_t i : {std::size_t{0}, std::size_t{57}, std::size_t{199}}) {
    const double z = rows[i]["z*"].get<double>();
    const double series = theory::fickian_mixing_fraction(theory::MixingGeometry::no_flux_walls,
                                                          z / 30.0, 1000.0, 0.5, 1.0 / 30.0)
                              .value;
    EXPECT_NEAR(rows[i]["rho(t*=1000)"].get<double>(), series, 1e-4) << "z* = " << z;
  }
  std::ofstream(path) << "-15 1.0 0.5\n";
  EXPECT_THROW(run({"theory", "drift-diffusion", "--profiles", path}), std::invalid_argument);
}

TEST(TheoryCli, BadInputIsAClearError) {
  const auto expect_invalid = [](std::vector<std::string> args, const std::string& fragment) {
    try {
      run(args);
      ADD_FAILURE() << "no error for " << args[1];
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_invalid({"theory", "temperature", "--phi", "0.7"}, "outside [1e-06, 0.6)");
  expect_invalid({"theory", "temperature", "--phi", "0"}, "outside");
  expect_invalid({"theory", "temperature", "--phi", "0.3", "--e", "1.2"}, "outside (0, 1]");
  expect_invalid({"theory", "temperature", "--phi", "0.3", "--e", "1"}, "steady state");
  expect_invalid({"theory", "temperature", "--phi", "0.3", "--g0", "percus-yevick"}, "unknown g0");
  expect_invalid({"theory", "temperature", "--phi", "0.3:0.1:0.1"}, "range");
  expect_invalid({"theory", "temperature", "--phi", "abc"}, "not a number");
  expect_invalid({"theory", "stresses", "--phi", "0.3", "--model", "foo"}, "--model");
  expect_invalid({"theory", "mixing", "--D", "0.05", "--sigma-star", "0.03", "--z", "0.7"}, "z*");
  expect_invalid({"theory", "contact", "--law", "kelvin", "--gamma-n", "1e7"}, "over-damped");
  expect_invalid({"theory", "contact", "--law", "spring"}, "--law");
  // A missing required option is a CLI11 parse error (exit code from app.exit in main.cpp).
  EXPECT_THROW(run({"theory", "mixing", "--D", "0.05"}), CLI::ParseError);
}

TEST(TheoryCli, NonFiniteAndAbsurdOptionsAreErrors) {
  const auto expect_invalid = [](std::vector<std::string> args, const std::string& fragment) {
    try {
      run(args);
      ADD_FAILURE() << "no error for " << args[1] << " " << args[2] << " " << args.back();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  // T* ~ 1/phi^2 overflowed to inf at phi = 1e-300.
  expect_invalid({"theory", "temperature", "--phi", "1e-300"}, "--phi 1e-300 outside [1e-06,");
  // A given --T nan used to be taken for "no --T".
  expect_invalid({"theory", "diffusion", "--phi", "0.2", "--T", "nan"}, "--T nan outside (0,");
  expect_invalid({"theory", "diffusion", "--phi", "0.2", "--T", "inf"}, "--T inf outside");
  expect_invalid({"theory", "diffusion", "--phi", "0.2", "--Tz", "nan"}, "--Tz nan outside");
  expect_invalid({"theory", "mixture", "--phi", "0.2", "--T", "nan"}, "--T nan outside");
  expect_invalid({"theory", "temperature", "--phi", "0.2", "--phi-max", "nan"}, "--phi-max nan");
  expect_invalid({"theory", "mixing", "--D", "inf", "--sigma-star", "0.03"}, "--D inf outside");
  expect_invalid({"theory", "mixing", "--D", "0.05", "--sigma-star", "nan"}, "--sigma-star nan");
  expect_invalid({"theory", "mixing", "--D", "0.05", "--sigma-star", "0.03", "--t", "inf"},
                 "--t inf outside");
  expect_invalid({"theory", "drift-diffusion", "--Tc", "nan"}, "--Tc nan outside");
  expect_invalid({"theory", "drift-diffusion", "--length", "inf"}, "--length inf outside");
  expect_invalid({"theory", "drift-diffusion", "--cells", "2000000000"}, "--cells 2000000000");
  expect_invalid({"theory", "contact", "--V", "1e300"}, "--V 1e+300 outside");
  expect_invalid({"theory", "contact", "--K", "inf"}, "--K inf outside");
  expect_invalid({"theory", "contact", "--mass", "nan"}, "--mass nan outside");
  expect_invalid({"theory", "contact", "--sigma", "0"}, "--sigma 0 outside");
  expect_invalid({"theory", "cooling", "--T0", "inf"}, "--T0 inf outside");
  expect_invalid({"theory", "cooling", "--sigma", "nan"}, "--sigma nan outside");
  // In range, --T still selects the given temperature.
  const auto j = nlohmann::json::parse(
      run({"theory", "diffusion", "--phi", "0.2", "--T", "2", "--json"}));
  EXPECT_EQ(j["parameters"]["model"], "given T*");
  EXPECT_DOUBLE_EQ(j["rows"][0]["T*"].get<double>(), 2.0);
}

TEST(TheoryCli, SolverFailureIsReported) {
  // Drift-diffusion with negative effective diffusivity (strongly inelastic, dense): the
  // 13-moment model breaks down and the solver refuses instead of printing a wrong profile.
  try {
    run({"theory", "drift-diffusion", "--phi", "0.5", "--e", "0.3", "--cells", "40"});
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ill-posed"), std::string::npos) << e.what();
  }
}

TEST(TheoryCli, HelpNamesEquationAndSource) {
  CLI::App app{"test"};
  add_theory_command(app);
  auto* theory = app.get_subcommand("theory");
  for (const char* q : {"temperature", "stresses", "diffusion", "mixture", "mixing",
                        "drift-diffusion", "contact", "cooling"}) {
    const std::string help = theory->get_subcommand(q)->help();
    EXPECT_NE(help.find("="), std::string::npos) << q;  // an equation
    const bool cites = help.find("THEORY.md") != std::string::npos ||
                       help.find("paper") != std::string::npos ||
                       help.find("Eq.") != std::string::npos;
    EXPECT_TRUE(cites) << q << ": " << help;
  }
}

}  // namespace
}  // namespace granular::cli
