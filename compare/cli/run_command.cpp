/// @file run_command.cpp
/// `granular run SCENE [--set key=value ...] [--out DIR] [--force] [--quiet]`
/// `granular run --resume DIR/checkpoint.h5 [--set run.*|output.*=value ...] [--out DIR]`
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "compare/cli/commands.hpp"
#include "compare/distributed/process_group.hpp"
#include "compare/run_driver.hpp"
#include "sim/core/interrupt.hpp"
#include "sim/io/checkpoint.hpp"
#include "sim/io/scene_file.hpp"

namespace granular::cli {
namespace {

struct RunArgs {
  std::string scene;
  std::vector<std::string> sets;
  std::string out;
  std::string resume;
  bool quiet = false;
  bool force = false;
};

void run(const RunArgs& a) {
  if (compare::distributed::launcher_size() > 1)
    throw std::runtime_error(
        "granular run is one process, and " + std::to_string(compare::distributed::launcher_size()) +
        " ranks would all write the same run: under mpirun use granular sweep or granular validate");
  std::vector<io::Override> overrides;
  for (const auto& s : a.sets) overrides.push_back(io::parse_override(s));
  core::Scene scene;
  if (!a.resume.empty()) {
    if (!a.scene.empty())
      throw std::runtime_error(
          "give either a SCENE file or --resume CHECKPOINT, not both (the "
          "checkpoint carries its scene; --set may extend the run)");
    // The checkpoint carries the resolved scene; --set may change run lengths and output
    // cadence only.
    compare::check_resume_overrides(overrides);
    scene = io::parse_scene(io::read_checkpoint(a.resume).scene_toml, overrides, a.resume);
  } else if (!a.scene.empty()) {
    scene = io::load_scene(a.scene, overrides);
  } else {
    throw std::runtime_error("granular run needs a SCENE file or --resume CHECKPOINT");
  }
  compare::RunOptions opt;
  opt.out_dir = a.out;
  opt.resume_from = a.resume;
  opt.quiet = a.quiet;
  opt.force = a.force;
  opt.code_version = code_version();
  compare::install_interrupt_handler();
  compare::RunResult r;
  try {
    r = compare::run_scene(scene, opt);
  } catch (const core::Interrupted& e) {
    std::cerr << "granular: " << e.what() << "; nothing was saved\n";
    std::exit(130);
  }
  // With --quiet and --out the summary is only in DIR/summary.json; without --out it is the
  // run's only result and is printed anyway.
  if (!a.quiet || a.out.empty()) std::cout << r.summary_json << "\n";
  if (r.interrupted) {
    std::cerr << "granular: interrupted; "
              << (a.out.empty() ? "no --out: nothing saved"
                                : "final checkpoint written to " + a.out +
                                      "/checkpoint.h5 (continue with --resume)")
              << "\n";
    std::exit(130);
  }
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd =
      app.add_subcommand("run", "Run a scene (event-driven or DEM) and print its summary");
  cmd->add_option("scene", args->scene, "Scene file (TOML, see data/scenes/README.md)");
  // One key=value per --set, so that `--set k=v SCENE` leaves SCENE to the positional.
  cmd->add_option("--set", args->sets, "Override a scene key: --set particles.solid_fraction=0.3")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--out", args->out,
                  "Output directory: summary.json, trajectory.h5 and observables.h5 (H5MD), checkpoint.h5; must be "
                  "empty unless --force (or the directory of the --resume checkpoint)");
  cmd->add_option("--resume", args->resume,
                  "Continue from a checkpoint (bit for bit on the same build); --set may change "
                  "run.* lengths and output.* cadence only");
  cmd->add_flag("--force,--overwrite", args->force,
                "Write into a non-empty --out directory, replacing its files");
  cmd->add_flag("--quiet", args->quiet,
                "No progress lines; with --out, no summary on stdout (warnings still shown)");
  cmd->callback([args] { run(*args); });
}

}  // namespace granular::cli
