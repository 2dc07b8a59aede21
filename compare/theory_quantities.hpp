#pragma once
/// @file theory_quantities.hpp
/// The kinetic-theory quantities of steady simple shear at given (phi, e), each described once:
/// name, options with their defaults and help, the equation and its source, and the function
/// that evaluates it. Both front ends are generated from this table: `granular theory <name>`
/// (compare/cli/theory_command.cpp: the option parsing, ranges and printing) and the Python
/// module's granular.theory.<name> (compare/python). The evaluation takes a list of (phi, e)
/// points, so the CLI passes the outer product of its --phi and --e lists and Python its
/// broadcast arrays, and both get the same rows from the same code.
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
    kPoint,   ///< phi or e: one value per row (the CLI's value/list/range, Python's arrays)
    kNumber,  ///< an optional scalar (NaN default: not given)
    kChoice,  ///< a name from `choices` (its default in `default_text`)
  };
  std::string name;
  Kind kind = Kind::kNumber;
  std::string help;
  std::string default_text;  ///< kPoint: default value ("" = required); kChoice: the default
  std::vector<std::string> choices;
};

/// The arguments of one evaluation.
struct QuantityArgs {
  std::vector<std::pair<double, double>> points;  ///< (phi, e) of each row
  std::map<std::string, double> numbers;          ///< the kNumber options that were given
  std::map<std::string, std::string> choices;     ///< every kChoice option (defaults filled in)
};

/// The result: columns (inputs first) and one row per point.
struct QuantityTable {
  std::string quantity, equation, source;
  std::vector<std::pair<std::string, std::string>> parameters;
  std::vector<std::string> inputs;   ///< leading columns that echo the inputs
  std::vector<std::string> columns;  ///< all columns
  std::vector<std::vector<double>> rows;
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

/// temperature, stresses, diffusion, mixture.
[[nodiscard]] const std::vector<Quantity>& point_quantities();

/// The quantity of that name; throws std::invalid_argument listing the names otherwise.
[[nodiscard]] const Quantity& point_quantity(const std::string& name);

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
