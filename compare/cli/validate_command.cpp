/// @file validate_command.cpp
/// `granular validate [--quick | --full | --all] [--only NAME ...] [--out DIR] [--jobs N]
///                    [--force] [--no-figures] [--cases DIR] [--list]`
/// Runs the validation cases of data/validation/ (compare/VALIDATION.md), prints the table,
/// writes DIR/report.md with figures, and exits with status 1 if any case fails. Under
/// `mpirun -np K` the runs are spread over the ranks and rank 0 writes the same output.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>

#include "compare/cli/commands.hpp"
#include "compare/run_driver.hpp"
#include "compare/validation/report.hpp"
#include "compare/validation/runner.hpp"

namespace granular::cli {
namespace {

namespace fs = std::filesystem;
namespace val = compare::validation;

struct ValidateArgs {
  bool quick = false;
  bool full = false;
  bool bounded = false;
  bool all = false;
  std::vector<std::string> only;
  std::string out;
  int jobs = 1;
  bool force = false;
  bool no_figures = false;
  bool list = false;
  std::string cases = resource_root() + "/data/validation";
  double progress = 30.0;
  double rank_timeout = 120.0;
  std::string command_line;
  /// A suite was named (else --only picks its cases from every suite).
  [[nodiscard]] bool suite_flag() const { return quick || full || all || bounded; }
};

void validate(const ValidateArgs& a) {
  if (static_cast<int>(a.quick) + static_cast<int>(a.full) + static_cast<int>(a.all) +
          static_cast<int>(a.bounded) >
      1)
    throw std::runtime_error("give at most one of --quick, --full, --bounded, --all");
  const std::string suite = a.full ? "full" : a.all ? "all" : a.bounded ? "bounded" : "quick";
  if (a.list) {
    const auto all = val::load_cases(a.cases);
    for (const auto* c : val::select_cases(all, suite, a.only))
      std::cout << c->name << "  [" << c->suite << ", fig. " << c->figure << "]  " << c->observable
                << " vs " << val::describe(c->reference) << "\n";
    return;
  }
  val::SuiteOptions opt;
  opt.case_dir = a.cases;
  opt.out_dir = a.out.empty() ? "validate-" + suite : a.out;
  opt.suite = suite;
  opt.only = a.only;
  opt.jobs = a.jobs;
  opt.force = a.force;
  opt.code_version = code_version();
  opt.progress_interval_s = a.progress;
  opt.rank_timeout_s = a.rank_timeout;
  compare::install_interrupt_handler();
  const val::SuiteResult r = val::run_suite(opt, std::cerr);
  if (r.worker) return;  // an MPI rank other than 0: rank 0 reports
  std::cout << "\n" << val::format_table(r, false);
  int pass = 0, known = 0;
  for (const auto& c : r.cases) {
    pass += c.status == "PASS" || c.status == "XPASS";
    known += c.status == "KNOWN";
  }
  std::cout << "\n" << pass << "/" << r.cases.size() << " cases pass, " << known
            << " known disagreements; " << r.runs_executed
            << " runs simulated, wall time " << r.wall_s << " s\n";

  val::ReportOptions ro;
  ro.out_dir = opt.out_dir;
  ro.case_dir = a.cases;
  ro.figure_script =
      a.no_figures ? "" : resource_root() + "/compare/report/make_figures.py";
  ro.code_version = code_version();
  // --only without a suite flag takes its cases from every suite: the title says so.
  ro.suite = a.only.empty() || a.suite_flag() ? suite + " suite" : "selected cases";
  ro.command_line = a.command_line;
  const std::string report = val::write_report(r, ro, std::cerr);
  std::cout << "report: " << report << "\n" << std::flush;
  if (r.interrupted) {
    std::cerr << "granular validate: interrupted; rerun the same command to continue\n";
    std::exit(130);
  }
  if (!r.all_pass()) std::exit(1);
}

}  // namespace

void add_validate_command(CLI::App& app) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "Run the validation cases (data/validation) against kinetic theory and the paper");
  cmd->add_flag("--quick", args->quick, "Quick suite: small N, short runs (default)");
  cmd->add_flag("--full", args->full, "Full suite: the paper's N ~ 10,000 (hours; resumable)");
  cmd->add_flag("--bounded", args->bounded,
                "Bounded suite: shear between rough walls (paper Sec. IV; minutes per case)");
  cmd->add_flag("--all", args->all, "Every suite");
  cmd->add_option("--only", args->only, "Run only these cases (and the cases they reference)")
      ->take_all();
  cmd->add_option("--out", args->out, "Output directory (default validate-<suite>)");
  cmd->add_flag("--force", args->force, "Ignore cached results and rerun");
  cmd->add_flag("--no-figures", args->no_figures, "Skip the matplotlib figures");
  cmd->add_flag("--list", args->list, "List the selected cases and exit");
  cmd->add_option("--cases", args->cases, "Directory of case files")->capture_default_str();
  add_many_runs_options(*cmd, args->jobs, args->progress, args->rank_timeout);
  cmd->callback([args] {
    std::string c = "granular validate";
    if (args->suite_flag() || args->only.empty())
      c += args->full ? " --full" : args->all ? " --all" : args->bounded ? " --bounded" : " --quick";
    if (!args->only.empty()) c += " --only";
    for (const auto& n : args->only) c += " " + n;
    if (args->cases != resource_root() + "/data/validation") c += " --cases " + args->cases;
    if (!args->out.empty()) c += " --out " + args->out;
    if (args->jobs != 1) c += " --jobs " + std::to_string(args->jobs);
    if (args->force) c += " --force";
    args->command_line = c;
    validate(*args);
  });
}

}  // namespace granular::cli
