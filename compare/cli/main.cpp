/// @file main.cpp
/// The `granular` command-line program: run, theory, contact, validate, analyze, sweep.
#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>
#include <new>
#include <iostream>
#include <string>
#include <system_error>

#include "compare/cli/commands.hpp"
#include "compare/distributed/process_group.hpp"

const std::string& granular::cli::resource_root() {
  static const std::string root = [] {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      const std::filesystem::path share = exe.parent_path().parent_path() / "share" / "granular";
      if (std::filesystem::is_directory(share / "data" / "validation", ec)) return share.string();
    }
    return std::string(GRANULAR_SOURCE_DIR);
  }();
  return root;
}

void granular::cli::add_many_runs_options(CLI::App& cmd, int& jobs, double& progress,
                                          double& rank_timeout) {
  cmd.add_option("--jobs", jobs, "Runs at once in each process (threads)")->check(CLI::Range(1, 64));
  cmd.add_option("--progress", progress, "Seconds between progress lines per run")->capture_default_str();
  cmd.add_option("--rank-timeout", rank_timeout,
                 "Under MPI: seconds of silence after which a rank is lost and its runs go to "
                 "other ranks (needs mpirun --enable-recovery)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
}

int main(int argc, char** argv) {
  CLI::App app{"granular: simulations of sheared granular flows checked against kinetic theory"};
  app.set_version_flag("--version", std::string("granular ") + granular::cli::code_version());
  app.require_subcommand(1);
  granular::cli::add_run_command(app);
  // REGISTER: each area adds its add_*_command(app) call below this line.
  granular::cli::add_validate_command(app);
  granular::cli::add_analyze_command(app);
  granular::cli::add_contact_command(app);
  granular::cli::add_theory_command(app);
  granular::cli::add_sweep_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::bad_alloc&) {
    std::cerr << "granular: error: out of memory (an allocation failed); reduce particles.count "
                 "or the box volume (particles.solid_fraction), or free memory\n";
    granular::compare::distributed::abort_job_if_distributed(2);
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "granular: error: " << e.what() << "\n";
    granular::compare::distributed::abort_job_if_distributed(2);  // the other ranks would wait
    return 2;
  }
  return 0;
}
