#pragma once
/// @file runner.hpp
/// `granular validate`: runs the selected cases, measures, compares, caches.
///
/// Cache layout under OUT:
///   runs/<run key>.json    the run record (run_analysis.hpp) of one scene; cases with the same
///                          resolved scene share a run. Key: hash of the resolved scene text, the
///                          analysis version and the code version.
///   cases/<name>.json      the case result. Key: hash of the case file text, its run key, the run
///                          keys of referenced cases and the code version. A case whose key
///                          matches is not re-evaluated; a run whose record exists is not re-run.
/// Files are written atomically (temporary file + rename) as each run finishes, so an interrupted
/// suite continues where it stopped (granularity: one run; a run cut short is started again).
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "compare/validation/case_file.hpp"
#include "compare/validation/tolerance.hpp"

namespace granular::compare::validation {

/// 64-bit FNV-1a hash as 16 hex digits (stable across platforms and runs).
std::string fnv1a_hex(const std::string& text);

/// Cache key of the run of a case (see file comment).
std::string run_key(const ValidationCase& c, const std::string& code_version);

struct SuiteOptions {
  std::string case_dir;               ///< data/validation
  std::string out_dir;                ///< OUT
  std::string suite = "quick";        ///< "quick" | "full" | "all"
  std::vector<std::string> only;      ///< case names; empty = the whole suite
  int jobs = 1;                       ///< runs in parallel (threads) in each process
  double rank_timeout_s = 120.0;      ///< MPI: silence after which a rank's runs go elsewhere
  bool force = false;                 ///< ignore cached results
  std::string code_version = "unknown";
  double progress_interval_s = 30.0;  ///< wall seconds between progress lines per run
};

struct CaseResult {
  std::string name;
  std::string observable;
  std::string figure;
  std::string suite;
  std::string status;   ///< PASS | FAIL | ERROR
  Measured measured;
  ReferenceValue reference;
  std::string reference_text;   ///< describe(reference)
  std::string reference_note;   ///< details (e_eff, g0, source)
  std::string tolerance_text;
  std::string tolerance_reason;
  Verdict verdict;
  std::string note;             ///< measurement note or error message
  std::string run;              ///< run key
  bool cached = false;
  double run_wall_s = 0.0;
};

struct SuiteResult {
  std::vector<CaseResult> cases;
  int runs_total = 0;
  int runs_executed = 0;  ///< actually simulated in this invocation
  double wall_s = 0.0;
  bool interrupted = false;
  bool worker = false;    ///< an MPI rank other than 0: rank 0 holds the results
  [[nodiscard]] bool all_pass() const;
};

/// Runs the suite over this process's threads, or over the ranks of an MPI job (every rank calls
/// it; rank 0 writes the cache and gets the results: distributed/task_farm.hpp). Started runs
/// leave claims in OUT/runs (see there). Progress lines go to `log`. Throws CaseFileError for bad case files (before
/// anything runs) and std::invalid_argument for an unknown --only name.
SuiteResult run_suite(const SuiteOptions& options, std::ostream& log);

/// Cases of `all` selected by suite and names, plus the cases they reference (transitively).
std::vector<const ValidationCase*> select_cases(const std::vector<ValidationCase>& all,
                                                const std::string& suite,
                                                const std::vector<std::string>& only);

/// A referenced case and its run record (nullptrs when unknown).
struct CaseLookupResult {
  const ValidationCase* case_file = nullptr;
  const nlohmann::json* record = nullptr;
};
using CaseLookup = std::function<CaseLookupResult(const std::string& case_name)>;

/// Evaluates one case from run records (no simulation): measures, evaluates the reference and
/// applies the tolerance. Never throws: problems give status ERROR with the message in `note`.
CaseResult evaluate_case(const ValidationCase& c, const nlohmann::json& run_record,
                         const CaseLookup& lookup);

/// Measured value of an observable in a run record (free_time_alpha needs the case's window).
Measured measured_value(const nlohmann::json& run_record, const std::string& observable,
                        const ValidationCase* for_case, std::string* note);

/// The text table printed by `granular validate` (and put into report.md).
std::string format_table(const SuiteResult& r, bool markdown);

}  // namespace granular::compare::validation
