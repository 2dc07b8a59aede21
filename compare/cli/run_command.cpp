/// @file run_command.cpp
/// `granular run SCENE [--set key=value ...] [--out DIR] [--resume CHECKPOINT] [--quiet]`
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "compare/cli/commands.hpp"
#include "compare/run_driver.hpp"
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
};

void run(const RunArgs& a) {
  std::vector<io::Override> overrides;
  for (const auto& s : a.sets) overrides.push_back(io::parse_override(s));
  core::Scene scene;
  if (!a.resume.empty()) {
    // The checkpoint carries the resolved scene; --set may extend the run (e.g. run.duration).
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
  opt.code_version = code_version();
  compare::install_interrupt_handler();
  const compare::RunResult r = compare::run_scene(scene, opt);
  std::cout << r.summary_json << "\n";
  if (r.interrupted) {
    std::cerr << "granular: interrupted; final checkpoint written"
              << (a.out.empty() ? " (no --out: nothing saved)" : " to " + a.out + "/checkpoint.h5")
              << "\n";
    std::exit(130);
  }
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a scene (event-driven or DEM) and print its summary");
  cmd->add_option("scene", args->scene, "Scene file (TOML, see README 'Scene files')");
  cmd->add_option("--set", args->sets, "Override a scene key: --set particles.solid_fraction=0.3")
      ->take_all();
  cmd->add_option("--out", args->out,
                  "Output directory: summary.json, trajectory.h5 (H5MD), checkpoint.h5");
  cmd->add_option("--resume", args->resume, "Continue from a checkpoint (bit for bit)");
  cmd->add_flag("--quiet", args->quiet, "No progress lines on stderr");
  cmd->callback([args] { run(*args); });
}

}  // namespace granular::cli
