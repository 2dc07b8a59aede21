/// @file analyze_command.cpp
/// `granular analyze FILE.h5 <observable> [options] [--json]` and `granular analyze SIGNAL pdf|cwt`:
/// the options of compare::analyze (compare/offline_analysis.hpp), printed as text or JSON.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "compare/cli/commands.hpp"
#include "compare/offline_analysis.hpp"

namespace granular::cli {

void add_analyze_command(CLI::App& app) {
  auto args = std::make_shared<compare::AnalyzeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "analyze",
      "Off-line observables of an H5MD trajectory (profiles, pdf, q6, msd, mixing, sk), or its "
      "frames exported for viewers (export)");
  cmd->add_option("file", args->file,
                  "trajectory.h5 written by `granular run --out`; or a signal: FILE.csv (header, "
                  "then time [s], value) or FILE.h5:OBSERVABLE[k] (e.g. "
                  "observables.h5:wall_top/P_star_az[2])")
      ->required();
  cmd->add_option("observable", args->observable,
                  "trajectory: profiles | pdf | q6 | msd | mixing | sk (free times: on-line only) | "
                  "export (frames as extxyz or a LAMMPS dump, --format, --output); signal: pdf | cwt")
      ->required();
  for (const compare::AnalyzeOption& o : compare::analyze_options()) {
    const std::string flag = "--" + o.name + (o.alias.empty() ? "" : "," + o.alias);
    CLI::Option* added = nullptr;
    switch (o.kind) {
      case compare::AnalyzeOption::Kind::kCount: added = cmd->add_option(flag, o.count(*args), o.help); break;
      case compare::AnalyzeOption::Kind::kNumber: added = cmd->add_option(flag, o.number(*args), o.help); break;
      case compare::AnalyzeOption::Kind::kText: added = cmd->add_option(flag, o.text(*args), o.help); break;
      case compare::AnalyzeOption::Kind::kFlag: added = cmd->add_flag(flag, o.flag(*args), o.help); break;
    }
    if (o.show_default) added->capture_default_str();
  }
  cmd->add_flag("--json", args->json_out, "JSON output");
  cmd->callback([args] {
    const compare::AnalysisOutput out = compare::analyze(*args);
    if (args->json_out)
      std::cout << out.json << "\n";
    else
      std::cout << out.text;
  });
}

}  // namespace granular::cli
