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
  cmd->add_option("--layers", args->layers, "Layers along z (profiles, pdf, mixing)")->capture_default_str();
  cmd->add_option("--cutoff", args->cutoff, "Q6 bond cutoff in sigma")->capture_default_str();
  cmd->add_option("--max-lag", args->max_lag, "MSD lags in frames (default frames/4)");
  cmd->add_option("--modes", args->modes, "S(k_z): modes k = 2 pi m / L_z, m = 1..M")->capture_default_str();
  cmd->add_option("--from", args->t_from, "First frame time t* (signals: first sample time in s)");
  cmd->add_option("--to", args->t_to, "Last frame time t* (signals: last sample time in s)");
  cmd->add_option("--range", args->velocity_range, "PDF range [-r, r]")->capture_default_str();
  cmd->add_option("--bins", args->bins, "PDF bins (odd)")->capture_default_str();
  cmd->add_option("--tracer-slab", args->tracer_slab,
                  "msd: tracers are the grains with |z/L_z| below this at each origin (default 0.1 "
                  "between walls, all grains otherwise; 0 = all)");
  cmd->add_option("--signal-bins", args->signal_bins, "signal pdf: bins over [min, max]")->capture_default_str();
  cmd->add_option("--periods", args->periods, "cwt: Fourier periods, geometric")->capture_default_str();
  cmd->add_option("--period-min", args->period_min, "cwt: smallest period [s] (default 4 dt)");
  cmd->add_option("--period-max", args->period_max, "cwt: largest period [s] (default duration / 3)");
  cmd->add_option("--omega0", args->omega0, "cwt: Morlet centre frequency")->capture_default_str();
  cmd->add_option("--max-times", args->max_times, "cwt --json: modulus map columns at most")->capture_default_str();
  cmd->add_option("--format", args->format, "export: extxyz | lammps-dump")->capture_default_str();
  cmd->add_option("--output,-o", args->output, "export: the file to write");
  cmd->add_flag("--unwrapped", args->unwrapped,
                "export: positions continuous in time (image and Lees-Edwards shifts undone)");
  cmd->add_flag("--force", args->force, "export: replace an existing --output file");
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
