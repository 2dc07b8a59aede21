#pragma once
/// @file theory_quantities.hpp
/// The kinetic-theory quantities of `granular theory`, each described once: name, options with
/// their defaults and help, the equation and its source, and the function that evaluates it.
/// Both front ends are generated from this table: `granular theory <name>`
/// (compare/cli/theory_command.cpp: the option parsing and printing) and the Python module's
/// granular.theory.<name> (compare/python). The evaluation takes a list of points (the values
/// of the quantity's row options, e.g. (phi, e)), so the CLI passes every combination of its
/// lists and Python its broadcast arrays, and both get the same rows from the same code.
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "theory/radial_distribution.hpp"

namespace granular::compare {

inline constexpr double kNotGiven = std::numeric_limits<double>::quiet_NaN();

/// One option of a quantity, named as on the command line without the dashes ("phi", "g0",
/// "phi-max", "T"); Python uses the same name with '-' as '_'.
struct QuantityOption {
  enum class Kind {
    kSweep,   ///< one value per row (phi, e, z, V, t): the CLI's value/list/range, Python's
              ///< arrays; the rows run over every combination (CLI) or the broadcast (Python)
    kList,    ///< a list of values that is not a row (output times): value/list/range, arrays
    kNumber,  ///< a scalar
    kChoice,  ///< a name from `choices`
    kText,    ///< free text (a file name)
    kFlag,    ///< on or off
  };
  std::string name;
  Kind kind = Kind::kNumber;
  std::string help;
  /// The default as the CLI would read it ("0.93", "-0.5:0.5:0.1", "walls"); "" = none: a
  /// kSweep without one is required, a kNumber or kText without one is "not given" unless set.
  std::string default_text;
  std::vector<std::string> choices;
  bool required = false;  ///< a kNumber or kText that must be given
};

/// The arguments of one evaluation.
struct QuantityArgs {
  /// One entry per row: the values of the kSweep options, in the order the options list them.
  std::vector<std::vector<double>> points;
  std::map<std::string, std::vector<double>> lists;  ///< kList options (defaults filled in)
  std::map<std::string, double> numbers;  ///< kNumber options given, or with a default
  std::map<std::string, std::string> choices;  ///< kChoice (defaults filled in) and kText given
  std::map<std::string, bool> flags;           ///< kFlag options (false unless set)
};

/// A parameter of the result: text or number (JSON keeps the type).
struct QuantityParameter {
  std::string name;
  std::string text;
  double number = 0.0;
  bool is_number = false;
  bool is_count = false;  ///< a whole number (JSON writes it without a fraction)
};

/// The result: columns (inputs first) and one row per point, and further tables (a force-time
/// curve) when a quantity has them.
struct QuantityTable {
  std::string quantity, equation, source;
  std::vector<QuantityParameter> parameters;
  std::vector<std::string> inputs;   ///< leading columns that echo the inputs
  std::vector<std::string> columns;  ///< all columns
  std::vector<std::vector<double>> rows;
  std::vector<std::string> notes;
  std::vector<QuantityTable> more;

  void set(const std::string& name, const std::string& value) { parameters.push_back({name, value, 0.0, false}); }
  void set(const std::string& name, double value) { parameters.push_back({name, "", value, true}); }
  void set_count(const std::string& name, long value) {
    parameters.push_back({name, "", static_cast<double>(value), true, true});
  }
};

struct Quantity {
  std::string name;
  std::string help;  ///< what it is, its equations and their sources (CLI help, Python docstring)
  std::vector<QuantityOption> options;
  /// Throws std::invalid_argument for input outside the theory's range (naming the option as
  /// the CLI writes it, e.g. "--phi 0.7 outside [1e-06, 0.6) for the carnahan-starling g0
  /// closure") and std::runtime_error when a result is not finite or a solver fails.
  std::function<QuantityTable(const QuantityArgs&)> evaluate;
};

/// "a:b:step" (inclusive of b up to rounding), "v1,v2,...", or a single value; the errors name
/// the option.
[[nodiscard]] std::vector<double> parse_values(const std::string& text, const std::string& option);

/// Every quantity of `granular theory`: temperature, stresses, diffusion, mixture, mixing,
/// drift-diffusion, contact, cooling.
[[nodiscard]] const std::vector<Quantity>& theory_quantities();

/// The quantity of that name; throws std::invalid_argument listing the names otherwise.
[[nodiscard]] const Quantity& theory_quantity(const std::string& name);

/// "%.10g": how option values are quoted in error messages.
[[nodiscard]] std::string number_text(double v);

// ---- checks shared with the CLI's other quantities (messages name the CLI option) ----------

/// Below phi = 1e-6 the mean free path exceeds 1e5 sigma and T* ~ 1/phi^2 runs out of the
/// range where the dense-gas theories mean anything (it overflows near phi = 1e-154).
inline constexpr double kMinSolidFraction = 1e-6;
inline constexpr double kMaxReducedTemperature = 1e6;  ///< T* ~ 1/(1 - e): e = 1 - 1e-6 and beyond

/// Throws std::invalid_argument unless v is finite and inside the interval (closed ends unless
/// `open_lo`/`open_hi`), naming the option, the value and the interval.
void check_option(double v, const std::string& option, double lo, double hi, bool open_lo = false,
                  bool open_hi = false);
/// Every row value must be finite (a table of T*, stresses or transport coefficients has no
/// legitimate infinity or NaN); std::runtime_error naming the column otherwise.
void check_finite_row(const std::vector<double>& row, const std::vector<std::string>& columns);
/// g0(phi) for phi in [1e-6, the closure's limit); std::invalid_argument naming --phi otherwise.
[[nodiscard]] double checked_chi(const theory::RadialDistribution& closure, double phi);
/// e in (0, 1], and e < 1 for a steady state.
void check_restitution(double e, bool steady);

}  // namespace granular::compare
