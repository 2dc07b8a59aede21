#pragma once
/// @file commands.hpp
/// Each `granular` subcommand registers itself on the CLI11 app. One file per verb.
#include <string>

namespace CLI {
class App;
}

namespace granular::cli {

/// Version string recorded in every output (git describe at configure time).
const char* code_version();

/// Where the validation cases, scenes and the figure script are: `<prefix>/share/granular` for an
/// installed program (`<prefix>/bin/granular`), else the source tree it was built from. Both hold
/// data/validation, data/scenes and compare/report/make_figures.py.
const std::string& resource_root();

/// The options of the commands that run many runs (validate, sweep): runs at once per process,
/// seconds between progress lines, and the silence after which an MPI rank is lost.
void add_many_runs_options(CLI::App& cmd, int& jobs, double& progress, double& rank_timeout);

void add_run_command(CLI::App& app);       // run_command.cpp      (issue 2, 5)
// COMMANDS: each area adds its declaration below this line.
void add_validate_command(CLI::App& app);  // validate_command.cpp (issue 4)
void add_analyze_command(CLI::App& app);   // analyze_command.cpp  (issue 4)
void add_contact_command(CLI::App& app);   // contact_command.cpp  (issue 5, DEM)
void add_theory_command(CLI::App& app);    // theory_command.cpp   (issue 3)
void add_sweep_command(CLI::App& app);     // sweep_command.cpp    (issue 15)

}  // namespace granular::cli
