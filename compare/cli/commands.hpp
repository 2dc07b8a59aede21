#pragma once
/// @file commands.hpp
/// Each `granular` subcommand registers itself on the CLI11 app. One file per verb.
namespace CLI {
class App;
}

namespace granular::cli {

/// Version string recorded in every output (git describe at configure time).
const char* code_version();

void add_run_command(CLI::App& app);       // run_command.cpp      (issue 2, 5)
// COMMANDS: each area adds its declaration below this line.

}  // namespace granular::cli
