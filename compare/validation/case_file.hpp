#pragma once
/// @file case_file.hpp
/// Validation case files (data/validation/*.toml): one scene, one measured observable, one
/// reference and one tolerance with its reason. The format is described in compare/VALIDATION.md;
/// unknown keys are errors, as in scene files.
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "compare/validation/tolerance.hpp"
#include "sim/core/scene.hpp"

namespace granular::compare::validation {

/// Schema version of validation case files; the loader rejects other versions.
inline constexpr int kCaseSchemaVersion = 1;

/// The fixed list of observables a case can measure (names as written in case files).
/// Every run measures all of them; a case picks one.
const std::vector<std::string>& observable_names();

/// Reference computed by a theory function of the scene (see references.hpp for the list).
/// Argument values are TOML scalars kept as text: numbers ("0.65"), strings ("seed"), or
/// "measured:<observable>" to insert a value measured in the same run.
struct TheoryReference {
  std::string function;
  std::map<std::string, std::string> args;
};

/// A published number (or range) with its source.
struct PublishedReference {
  std::optional<double> value;
  double error = 0.0;                ///< quoted uncertainty (0 when none is given)
  std::optional<double> low, high;   ///< a published range instead of a value
  std::string source;                ///< citation: paper, figure/section, SPEC/THEORY section
};

/// The value another case measured (its observable, or a different one of its run).
struct CaseReference {
  std::string case_name;
  std::string observable;  ///< empty: the referenced case's own observable
};

/// Another observable of the same run (e.g. mixing D* against the MSD D*), times `factor`.
struct MeasuredReference {
  std::string observable;
  double factor = 1.0;
};

using Reference = std::variant<TheoryReference, PublishedReference, CaseReference, MeasuredReference>;

/// Where the case's scene comes from: a scene file plus overrides, or an inline [scene] table
/// plus overrides. `resolved` is the parsed, validated scene.
struct CaseScene {
  std::string file;       ///< absolute path of the base scene file ("" for an inline scene)
  std::string inline_toml;
  std::vector<std::pair<std::string, std::string>> overrides;  ///< dotted key, TOML value text
  core::Scene resolved;
};

struct ValidationCase {
  std::string name;         ///< unique; the file stem by default
  std::string path;         ///< case file path
  std::string file_text;    ///< raw text of the case file (hashed for the cache)
  std::string description;
  std::string figure;       ///< paper figure this case belongs to ("2b", "3", ...), for the report
  std::string suite;        ///< "quick" | "full"
  CaseScene scene;
  std::string observable;   ///< one of observable_names()
  /// Observable options (free_time_alpha: tau_window = [lo, hi] in mean free times).
  std::map<std::string, std::vector<double>> measure_options;
  Reference reference;
  Tolerance tolerance;
  /// Non-empty: a disagreement that was measured, investigated and explained (the text says
  /// how). Such a case reports KNOWN when it fails and XPASS when it passes; neither fails the
  /// suite, so the quick suite stays a gate for every other case while the finding stays visible.
  std::string known_disagreement;
  /// Non-empty: the run starts from the final state of this other case's run (scene key
  /// initial.from, sim/io/handover.hpp), e.g. rough grains shearing a crystal that smooth ones
  /// formed (Figs. 16-17). That run is then kept with its checkpoint under runs/<key>/.
  std::string start_from;
};

/// Thrown for any problem in a case file; the message names the file and the key.
class CaseFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses a case from TOML text. `path` names the file in messages and gives the default name
/// (its stem) and the directory relative to which `scene_file` is resolved.
ValidationCase parse_case(const std::string& toml_text, const std::string& path);

/// Reads and parses one case file.
ValidationCase load_case(const std::string& path);

/// All *.toml files directly in `dir`, sorted by name, parsed. Throws CaseFileError on the first
/// bad file and on duplicate names.
std::vector<ValidationCase> load_cases(const std::string& dir);

/// Short text form of a reference ("theory T_star_lsjc(g0=seed)", "published 0.059 [source]").
std::string describe(const Reference& reference);

}  // namespace granular::compare::validation
