/// @file sweep_command.cpp
/// `granular sweep SCENE --vary key=v1,v2,... [--vary ...] [--set key=value ...] --out DIR
///                [--jobs N] [--force] [--list]`
/// One run per point of the product of the varied keys (compare/sweep.hpp); under
/// `mpirun -np K` the points are spread over the ranks. Rerunning the command runs only the
/// points that have no result yet.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "compare/cli/commands.hpp"
#include "compare/run_driver.hpp"
#include "compare/sweep.hpp"

namespace granular::cli {
namespace {

struct SweepArgs {
  std::string scene;
  std::vector<std::string> vary;
  std::vector<std::string> sets;
  std::string out;
  int jobs = 1;
  bool force = false;
  bool list = false;
  double progress = 30.0;
  double rank_timeout = 120.0;
};

void sweep(const SweepArgs& a) {
  compare::SweepOptions opt;
  opt.scene_path = a.scene;
  for (const auto& s : a.sets) opt.sets.push_back(io::parse_override(s));
  for (const auto& v : a.vary) opt.axes.push_back(compare::parse_axis(v));
  opt.out_dir = a.out;
  opt.jobs = a.jobs;
  opt.force = a.force;
  opt.code_version = code_version();
  opt.progress_interval_s = a.progress;
  opt.rank_timeout_s = a.rank_timeout;
  if (a.list) {
    for (const auto& p : compare::plan_sweep(opt)) {
      std::cout << p.name;
      for (const auto& [k, v] : p.values) std::cout << "  " << k << "=" << v;
      std::cout << "\n";
    }
    return;
  }
  if (a.out.empty()) throw std::runtime_error("granular sweep needs --out DIR (or --list)");
  compare::install_interrupt_handler();
  const compare::SweepResult r = compare::run_sweep(opt, std::cerr);
  if (r.worker) return;
  std::cout << r.table << "\n"
            << r.points << " points: " << r.cached << " cached, " << r.executed << " run, " << r.failed
            << " failed; results in " << a.out << "/sweep.csv and sweep.json\n"
            << std::flush;
  if (r.interrupted) {
    std::cerr << "granular sweep: interrupted; rerun the same command to finish the missing points\n";
    std::exit(130);
  }
  if (r.failed > 0 || r.cached + r.executed < r.points) std::exit(1);
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sweep", "Run a scene over a grid of parameter values (threads, or MPI ranks under mpirun)");
  cmd->add_option("scene", args->scene, "Scene file (TOML)")->required();
  cmd->add_option("--vary", args->vary,
                  "A key and its values: --vary particles.solid_fraction=0.2,0.3,0.4 or "
                  "key=start:stop:count; several --vary make a grid (the last changes fastest)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->required();
  cmd->add_option("--set", args->sets, "Override a scene key for every point")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--out", args->out, "Output directory (a rerun continues it)");
  cmd->add_flag("--force", args->force, "Rerun every point; accept a directory holding another sweep");
  cmd->add_flag("--list", args->list, "Print the points and exit");
  add_many_runs_options(*cmd, args->jobs, args->progress, args->rank_timeout);
  cmd->callback([args] { sweep(*args); });
}

}  // namespace granular::cli
