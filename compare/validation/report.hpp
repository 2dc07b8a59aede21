#pragma once
/// @file report.hpp
/// The validation report: theory curves for the figures (OUT/theory_curves.json), the figures
/// (compare/report/make_figures.py, run with /usr/bin/python3), and OUT/report.md with the case
/// table and a section on where the toolkit and the paper disagree, with the size of each
/// difference.
#include <iosfwd>
#include <string>
#include <vector>

#include "compare/validation/runner.hpp"

namespace granular::compare::validation {

struct ReportOptions {
  std::string out_dir;
  std::string case_dir;
  std::string figure_script;          ///< path of make_figures.py ("" = no figures)
  std::string python = "/usr/bin/python3";
  std::string code_version;
  std::string suite;                  ///< for the title: "quick suite", "selected cases", ...
  std::string command_line;           ///< recorded in the report
};

/// Theory curves (T*, T_z*, D_z*, mean free time against phi) for every restitution law that
/// occurs among the selected cases, as JSON text. See the file comment.
std::string theory_curves_json(const std::vector<const ValidationCase*>& cases);

/// Fig. 8: the force-time curves of a binary collision of 4.8 mm glass beads at 0.56 m/s with
/// the paper's linear and nonlinear (Hertz, G_n(V)) laws, as JSON text (SI).
std::string contact_curves_json();

/// Writes theory_curves.json and contact_curves.json, runs the figure script (its failure is reported, not fatal) and
/// writes report.md. Returns the path of report.md.
std::string write_report(const SuiteResult& result, const ReportOptions& options, std::ostream& log);

}  // namespace granular::compare::validation
