/// @file theory_command.cpp
/// `granular theory <quantity> [options] [--json]`: kinetic-theory predictions from theory/.
/// Quantities: temperature, stresses, diffusion, mixture, mixing, drift-diffusion, contact,
/// cooling. Each prints one value, or a table over a range (`--phi 0.1:0.55:0.05`, `--e 0.8,0.9`),
/// and
/// `--json` prints the same as machine-readable JSON. Bad input throws std::invalid_argument and a
/// solver that fails throws std::runtime_error; main.cpp turns both into exit code 2.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "compare/cli/commands.hpp"
#include "compare/theory_quantities.hpp"
#include "theory/contact.hpp"
#include "theory/cooling.hpp"
#include "theory/diffusion.hpp"
#include "theory/drift_diffusion.hpp"
#include "theory/gaussian_closure.hpp"
#include "theory/mixing_series.hpp"
#include "theory/mixture.hpp"
#include "theory/radial_distribution.hpp"
#include "theory/simple_shear.hpp"

namespace granular::cli {
namespace {

namespace th = granular::theory;
using nlohmann::json;
using compare::check_finite_row;
using compare::check_option;
using compare::check_restitution;
using compare::checked_chi;
using compare::kMaxReducedTemperature;
using compare::number_text;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Scalar option bounds. The dimensionless ones are generous for granular matter; the
/// dimensional ones match the scene-file ranges (sim/core/scene.hpp, core::limits).
constexpr double kMaxReducedTime = 1e8;         ///< t* = gamma_dot t, far beyond any run
constexpr double kMinDiameter = 1e-9, kMaxDiameter = 1e3;  ///< [m]
constexpr double kMinDensity = 1e-3, kMaxDensity = 1e6;    ///< [kg/m^3]
constexpr double kMinSpeed = 1e-6, kMaxSpeed = 1e4;        ///< [m/s]
constexpr double kMaxStiffness = 1e15;  ///< k_n [kg/s^2], K [Pa m^(1/2)]: far above steel
/// "a:b:step" (inclusive of b up to rounding), "v1,v2,...", or a single value.
std::vector<double> parse_values(const std::string& text, const std::string& option) {
  const auto to_double = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || s.empty() || !std::isfinite(v)) {
      throw std::invalid_argument(option + ": '" + s + "' is not a number (use a value, a list " +
                                  "v1,v2 or a range start:stop:step)");
    }
    return v;
  };
  std::vector<double> values;
  if (text.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    std::string part;
    while (std::getline(ss, part, ':')) parts.push_back(part);
    if (parts.size() != 3) {
      throw std::invalid_argument(option + ": range '" + text + "' must be start:stop:step");
    }
    const double start = to_double(parts[0]);
    const double stop = to_double(parts[1]);
    const double step = to_double(parts[2]);
    if (!(step > 0.0) || stop < start) {
      throw std::invalid_argument(option + ": range '" + text +
                                  "' needs step > 0 and stop >= start");
    }
    const double count = std::floor((stop - start) / step + 1e-9);
    if (count > 1e5) throw std::invalid_argument(option + ": range '" + text + "' is too long");
    for (int i = 0; i <= static_cast<int>(count); ++i) values.push_back(start + i * step);
  } else {
    std::stringstream ss(text);
    std::string part;
    while (std::getline(ss, part, ',')) values.push_back(to_double(part));
  }
  if (values.empty()) throw std::invalid_argument(option + ": no value given");
  return values;
}

/// A result table: printed as one bare value (one row, one result column), an aligned text
/// table, or JSON.
struct Table {
  std::string quantity;
  std::string equation;
  std::string source;
  json parameters = json::object();
  std::vector<std::string> inputs;   ///< leading columns that echo the inputs
  std::vector<std::string> columns;  ///< all columns (inputs first)
  std::vector<std::vector<double>> rows;
  std::vector<std::string> notes;
};

void print_table(const Table& t, bool as_json, std::ostream& out) {
  if (as_json) {
    json j;
    j["quantity"] = t.quantity;
    j["equation"] = t.equation;
    j["source"] = t.source;
    j["parameters"] = t.parameters;
    j["columns"] = t.columns;
    json rows = json::array();
    for (const auto& r : t.rows) {
      json row = json::object();
      for (std::size_t c = 0; c < t.columns.size(); ++c) row[t.columns[c]] = r[c];
      rows.push_back(row);
    }
    j["rows"] = rows;
    if (!t.notes.empty()) j["notes"] = t.notes;
    out << j.dump(2) << "\n";
    return;
  }
  if (t.rows.size() == 1 && t.columns.size() == t.inputs.size() + 1) {
    out << number_text(t.rows[0].back()) << "\n";
    return;
  }
  out << "# " << t.quantity << ": " << t.equation << "\n# source: " << t.source << "\n";
  for (const auto& n : t.notes) out << "# " << n << "\n";
  std::vector<std::size_t> width(t.columns.size());
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : t.rows) {
    std::vector<std::string> row;
    for (double v : r) {
      char buffer[64];
      std::snprintf(buffer, sizeof(buffer), "%.6g", v);
      row.emplace_back(buffer);
    }
    cells.push_back(std::move(row));
  }
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    width[c] = t.columns[c].size();
    for (const auto& r : cells) width[c] = std::max(width[c], r[c].size());
  }
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    out << (c ? "  " : "") << std::string(width[c] - t.columns[c].size(), ' ') << t.columns[c];
  }
  out << "\n";
  for (const auto& r : cells) {
    for (std::size_t c = 0; c < r.size(); ++c) {
      out << (c ? "  " : "") << std::string(width[c] - r[c].size(), ' ') << r[c];
    }
    out << "\n";
  }
}

/// --g0 and --phi-max, shared by the kinetic-theory quantities.
struct ClosureOptions {
  std::string g0 = "carnahan-starling";
  double phi_max = kNaN;
  CLI::Option* phi_max_option = nullptr;

  void add(CLI::App* app) {
    std::string names;
    for (const auto& n : th::g0_model_names()) names += (names.empty() ? "" : ", ") + n;
    app->add_option("--g0", g0, "pair distribution at contact g0(phi): " + names)
        ->capture_default_str();
    phi_max_option = app->add_option(
        "--phi-max", phi_max,
        "packing parameter of the g0 closure (phi_max, phi_c or phi_m; default: the "
        "closure's own, seed 0.65)");
  }
  [[nodiscard]] th::RadialDistribution closure() const {
    // NaN is the "closure's own" default: a given --phi-max must be a real packing fraction.
    if (phi_max_option && phi_max_option->count() > 0) check_option(phi_max, "--phi-max", 0.0, 1.0, true);
    return {th::parse_g0_model(g0), phi_max};
  }
};

// ------------------------------------------------------------------------------------------------

/// `granular theory <name>` of a quantity of the shared table (compare/theory_quantities.hpp):
/// its options as the table gives them, --phi and --e as value, list or range (every pair of
/// the two lists is a row, phi first), and the printed table.
void add_point_quantity(CLI::App* theory, const compare::Quantity& q) {
  struct Options {
    std::map<std::string, std::string> text;  // kPoint and kChoice options
    std::map<std::string, double> numbers;
    std::map<std::string, CLI::Option*> number_options;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* c = theory->add_subcommand(q.name, q.help);
  for (const compare::QuantityOption& opt : q.options) {
    using Kind = compare::QuantityOption::Kind;
    const std::string flag = "--" + opt.name;
    if (opt.kind == Kind::kNumber) {
      o->numbers[opt.name] = compare::kNotGiven;
      o->number_options[opt.name] = c->add_option(flag, o->numbers[opt.name], opt.help);
      continue;
    }
    o->text[opt.name] = opt.default_text;
    auto* added = c->add_option(flag, o->text[opt.name], opt.help);
    if (opt.kind == Kind::kPoint && opt.default_text.empty())
      added->required();
    else
      added->capture_default_str();
  }
  c->add_flag("--json", o->json, "machine-readable output");
  c->callback([o, &q]() {
    compare::QuantityArgs a;
    // Given-ness comes from the command line, not from the NaN default (--T nan is an error).
    for (const auto& [name, option] : o->number_options)
      if (option->count() > 0) a.numbers[name] = o->numbers.at(name);
    for (const compare::QuantityOption& opt : q.options)
      if (opt.kind == compare::QuantityOption::Kind::kChoice) a.choices[opt.name] = o->text.at(opt.name);
    const std::vector<double> phis = parse_values(o->text.at("phi"), "--phi");
    const std::vector<double> es = parse_values(o->text.at("e"), "--e");
    for (double phi : phis)
      for (double e : es) a.points.emplace_back(phi, e);
    const compare::QuantityTable r = q.evaluate(a);
    Table t;
    t.quantity = r.quantity;
    t.equation = r.equation;
    t.source = r.source;
    for (const auto& [k, v] : r.parameters) t.parameters[k] = v;
    t.inputs = r.inputs;
    t.columns = r.columns;
    t.rows = r.rows;
    print_table(t, o->json, std::cout);
  });
}

void add_mixing(CLI::App* theory) {
  struct Options {
    std::string z = "-0.5:0.5:0.1", geometry = "walls";
    double t_star = 30.0, d_star = 0.0, sigma_star = 0.0, tolerance = 1e-12;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* c = theory->add_subcommand(
      "mixing",
      "Fickian mixing of two coloured halves (the paper's Eqs. 16-18, THEORY.md 1.8): light "
      "fraction Phi*(z*, t*) = 1/2 + sum_{n odd} (2/(n pi)) sin(2 n pi z*) exp(-4 pi^2 n^2 "
      "sigma*^2 D* t*) (periodic, Lees-Edwards, decoded Eq. 18) or sin(n pi z*) "
      "exp(-pi^2 n^2 sigma*^2 D* t*) (no-flux walls), z* = z/L_z. Summed until the stated "
      "truncation bound; prints value, error bound and terms used.");
  c->add_option("--z", o->z, "z* = z/L_z in [-1/2, 1/2]: value, list or range")
      ->capture_default_str();
  c->add_option("--t", o->t_star, "dimensionless time t* = gamma_dot t >= 0")
      ->capture_default_str();
  c->add_option("--D", o->d_star, "D* = D_z/(sigma^2 gamma_dot) > 0")->required();
  c->add_option("--sigma-star", o->sigma_star, "sigma* = sigma/L_z in (0, 1)")->required();
  c->add_option("--geometry", o->geometry, "walls | periodic")->capture_default_str();
  c->add_option("--tol", o->tolerance, "truncation-error bound")->capture_default_str();
  c->add_flag("--json", o->json, "machine-readable output");
  c->callback([o]() {
    th::MixingGeometry g{};
    if (o->geometry == "walls") {
      g = th::MixingGeometry::no_flux_walls;
    } else if (o->geometry == "periodic") {
      g = th::MixingGeometry::periodic;
    } else {
      throw std::invalid_argument("--geometry '" + o->geometry + "': use walls or periodic");
    }
    check_option(o->t_star, "--t", 0.0, kMaxReducedTime);
    check_option(o->d_star, "--D", 0.0, kMaxReducedTemperature, true);
    check_option(o->sigma_star, "--sigma-star", 0.0, 1.0, true, true);
    check_option(o->tolerance, "--tol", 0.0, 1.0, true, true);
    Table t;
    t.quantity = "mixing";
    t.equation =
        g == th::MixingGeometry::periodic
            ? "Phi* = 1/2 + sum_odd (2/(n pi)) sin(2 n pi z*) exp(-4 pi^2 n^2 sigma*^2 D* t*)"
            : "Phi* = 1/2 + sum_odd (2/(n pi)) sin(n pi z*) exp(-pi^2 n^2 sigma*^2 D* t*)";
    t.source = "Zamankhan et al. 2002 Eqs. 16-18; THEORY.md 1.8";
    t.parameters = {{"geometry", o->geometry},
                    {"t*", o->t_star},
                    {"D*", o->d_star},
                    {"sigma*", o->sigma_star},
                    {"tolerance", o->tolerance}};
    t.inputs = {"z*"};
    t.columns = {"z*", "Phi*", "error_bound", "terms"};
    for (double z : parse_values(o->z, "--z")) {
      const auto s =
          th::fickian_mixing_fraction(g, z, o->t_star, o->d_star, o->sigma_star, o->tolerance);
      t.rows.push_back({z, s.value, s.error_bound, static_cast<double>(s.terms)});
    }
    print_table(t, o->json, std::cout);
  });
}

/// Tabulated profiles z T D B U [D_T] (whitespace or comma separated, '#' comments), linearly
/// interpolated; a z outside the table is an error.
struct ProfileTable {
  std::vector<double> z;
  std::vector<std::vector<double>> columns;  // T, D, B, U, (D_T)

  static ProfileTable read(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::invalid_argument("--profiles: cannot open '" + path + "'");
    ProfileTable p;
    std::string line;
    int line_number = 0;
    std::size_t width = 0;
    while (std::getline(in, line)) {
      ++line_number;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
      for (char& ch : line) {
        if (ch == ',') ch = ' ';
      }
      std::stringstream ss(line);
      std::vector<double> values;
      double v = 0.0;
      while (ss >> v) values.push_back(v);
      if (!ss.eof()) {
        throw std::invalid_argument("--profiles " + path + ":" + std::to_string(line_number) +
                                    ": not a number");
      }
      if (values.empty()) continue;
      if (width == 0) width = values.size();
      if (values.size() != width || (width != 5 && width != 6)) {
        throw std::invalid_argument("--profiles " + path + ":" + std::to_string(line_number) +
                                    ": expected 5 or 6 columns z T D B U [D_T]");
      }
      if (!p.z.empty() && !(values[0] > p.z.back())) {
        throw std::invalid_argument("--profiles " + path + ": z must increase");
      }
      p.z.push_back(values[0]);
      p.columns.resize(width - 1);
      for (std::size_t c = 1; c < width; ++c) p.columns[c - 1].push_back(values[c]);
    }
    if (p.z.size() < 2) throw std::invalid_argument("--profiles " + path + ": need >= 2 rows");
    return p;
  }

  [[nodiscard]] th::Profile column(std::size_t c) const {
    return [this, c](double z) {
      if (z < this->z.front() || z > this->z.back()) {
        throw std::invalid_argument("--profiles: z* = " + number_text(z) +
                                    " outside the tabulated range");
      }
      const auto it = std::upper_bound(this->z.begin(), this->z.end(), z);
      const std::size_t i = std::min<std::size_t>(
          static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - this->z.begin() - 1, 0)),
          this->z.size() - 2);
      const double w = (z - this->z[i]) / (this->z[i + 1] - this->z[i]);
      return (1 - w) * columns[c][i] + w * columns[c][i + 1];
    };
  }
};

void add_drift_diffusion(CLI::App* theory) {
  struct Options {
    std::string times = "0:200:50", boundary = "walls", initial = "step", profiles;
    double phi = 0.2, e = 0.93, t_centre = kNaN, wall_ratio = 2.0, length = 30.0;
    int cells = 200;
    ClosureOptions closure;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* c = theory->add_subcommand(
      "drift-diffusion",
      "Drift-diffusion equation of the paper (Eq. 25, x-independent): d rho/dt* = d/dz*[D* d "
      "rho/dz* "
      "+ rho D_T* d lnT*/dz* + B* d(rho U*)/dz*], method of lines + SUNDIALS CVODE, zero-flux "
      "walls or periodic. Profiles from --profiles FILE (columns z* T* D* B* U* [D_T*]) or, by "
      "default, a uniform phi with T*(z) = T_c[1 + (r-1)(2z/L)^2] (hot walls, r = --wall-ratio) "
      "and the mixture coefficients of theory/MIXTURE_NOTE.md at each z.");
  c->add_option("--times", o->times, "output times t*: value, list or range")
      ->capture_default_str();
  c->add_option("--profiles", o->profiles, "file with columns z* T* D* B* U* [D_T*]");
  c->add_option("--phi", o->phi, "uniform solid fraction (default model)")->capture_default_str();
  c->add_option("--e", o->e, "restitution (default model)")->capture_default_str();
  auto* tc_option =
      c->add_option("--Tc", o->t_centre, "centre temperature T* (default: LSJC value at phi, e)");
  c->add_option("--wall-ratio", o->wall_ratio, "T*(wall)/T*(centre) > 0")->capture_default_str();
  c->add_option("--length", o->length, "L_z/sigma (domain [-L/2, L/2])")->capture_default_str();
  c->add_option("--cells", o->cells, "finite-volume cells")->capture_default_str();
  c->add_option("--boundary", o->boundary, "walls | periodic")->capture_default_str();
  c->add_option("--initial", o->initial, "step (light upper half) | uniform")
      ->capture_default_str();
  o->closure.add(c);
  c->add_flag("--json", o->json, "machine-readable output");
  c->callback([o, tc_option]() {
    th::DriftDiffusionProblem p;
    // L_z up to 1e6 sigma and 1e5 cells: far beyond any simulated box, and a CVODE system that
    // still solves in seconds.
    check_option(o->length, "--length", 0.0, 1e6, true);
    if (o->cells < 4 || o->cells > 100000) {
      throw std::invalid_argument("--cells " + std::to_string(o->cells) + " outside [4, 100000]");
    }
    const bool tc_given = tc_option->count() > 0;
    if (tc_given) check_option(o->t_centre, "--Tc", 0.0, kMaxReducedTemperature, true);
    check_option(o->wall_ratio, "--wall-ratio", 0.0, 1e3, true);
    p.z_min = -0.5 * o->length;
    p.z_max = 0.5 * o->length;
    p.cells = o->cells;
    if (o->boundary == "walls") {
      p.boundary = th::DriftDiffusionBoundary::no_flux_walls;
    } else if (o->boundary == "periodic") {
      p.boundary = th::DriftDiffusionBoundary::periodic;
    } else {
      throw std::invalid_argument("--boundary '" + o->boundary + "': use walls or periodic");
    }
    if (o->initial == "step") {
      p.initial_density = [](double z) { return z > 0.0 ? 1.0 : 0.0; };
    } else if (o->initial == "uniform") {
      p.initial_density = [](double) { return 1.0; };
    } else {
      throw std::invalid_argument("--initial '" + o->initial + "': use step or uniform");
    }
    p.output_times = parse_values(o->times, "--times");
    for (double time : p.output_times) check_option(time, "--times", 0.0, kMaxReducedTime);
    std::shared_ptr<ProfileTable> table;
    json parameters = {{"boundary", o->boundary},
                       {"cells", o->cells},
                       {"length", o->length},
                       {"initial", o->initial}};
    if (!o->profiles.empty()) {
      table = std::make_shared<ProfileTable>(ProfileTable::read(o->profiles));
      p.profiles.temperature = table->column(0);
      p.profiles.diffusion = table->column(1);
      p.profiles.mobility = table->column(2);
      p.profiles.potential = table->column(3);
      if (table->columns.size() == 5) p.profiles.thermal_diffusion = table->column(4);
      parameters["profiles"] = o->profiles;
    } else {
      const auto closure = o->closure.closure();
      check_restitution(o->e, !tc_given);
      const double chi = checked_chi(closure, o->phi);
      const double tc = tc_given ? o->t_centre : th::lsjc_temperature(o->phi, o->e, chi);
      if (!(tc > 0.0) || !(o->wall_ratio > 0.0)) {
        throw std::invalid_argument("--Tc and --wall-ratio must be positive");
      }
      const double phi = o->phi, e = o->e, ratio = o->wall_ratio, half = 0.5 * o->length;
      const auto temperature = [tc, ratio, half](double z) {
        return tc * (1.0 + (ratio - 1.0) * (z / half) * (z / half));
      };
      const auto coefficient = [=](auto member) {
        return [=](double z) {
          return th::binary_mixture_coefficients(phi, e, chi, temperature(z)).*member;
        };
      };
      p.profiles.temperature = temperature;
      p.profiles.diffusion = coefficient(&th::BinaryMixtureCoefficients::self_diffusion);
      p.profiles.thermal_diffusion = coefficient(&th::BinaryMixtureCoefficients::thermal_diffusion);
      p.profiles.mobility = coefficient(&th::BinaryMixtureCoefficients::mobility);
      p.profiles.potential = coefficient(&th::BinaryMixtureCoefficients::potential);
      parameters.update({{"phi", phi},
                         {"e", e},
                         {"g0", th::g0_model_name(closure.model)},
                         {"Tc*", tc},
                         {"wall_ratio", ratio}});
    }
    const auto s = th::solve_drift_diffusion(p);
    Table t;
    t.quantity = "drift-diffusion";
    t.equation = "d rho/dt* = d/dz*[D* d rho/dz* + rho D_T* d ln T*/dz* + B* d(rho U*)/dz*]";
    t.source = "Zamankhan et al. 2002 Eq. 25; method of lines + SUNDIALS CVODE (BDF)";
    t.parameters = parameters;
    t.parameters["cvode_steps"] = s.steps;
    t.inputs = {"z*"};
    t.columns = {"z*"};
    for (double time : s.times) t.columns.push_back("rho(t*=" + number_text(time) + ")");
    for (std::size_t i = 0; i < s.z.size(); ++i) {
      std::vector<double> row = {s.z[i]};
      for (const auto& d : s.density) row.push_back(d[i]);
      t.rows.push_back(std::move(row));
    }
    t.notes.push_back("amount sum(rho) h at the output times: " + number_text(s.amount.front()) +
                      " ... " + number_text(s.amount.back()) + "; CVODE steps " +
                      std::to_string(s.steps));
    print_table(t, o->json, std::cout);
  });
}

void add_contact(CLI::App* theory) {
  struct Options {
    std::string law = "hertz", speeds = "1.0", end = "overlap";
    double sigma = 4.8e-3, density = 2500.0, mass = kNaN, stiffness = 2.24e9, k_n = 6e4,
           gamma_n = 3162.0, v0 = 1.0;
    bool wall = false, curve = false, json = false;
  };
  auto o = std::make_shared<Options>();
  auto* c = theory->add_subcommand(
      "contact",
      "Normal impact of two spheres (or a sphere on a wall, --wall): contact time, restitution, "
      "peak force. hertz: F = K delta^(3/2), closed form T_c = 3.2181 (mu/K)^(2/5) V^(-1/5) "
      "(SPEC.md 2); damped-hertz: F = K delta^(3/2) + G_n(V) d(delta)/dt with G_n = 1.36 "
      "(V/V0)^0.6 "
      "+ 0.063 (V/V0)^2.8 kg/s (the paper, Sec. II B); kelvin: F = k_n delta + (1/2) m gamma_n "
      "d(delta)/dt (the paper's Eq. 12), t_c = pi (2k_n/m - gamma_n^2/4)^(-1/2), e = exp(-gamma_n "
      "t_c/2). All laws are also integrated with ARKODE (Dormand-Prince 5(4)) with root finding.");
  c->add_option("--law", o->law, "hertz | damped-hertz | kelvin")->capture_default_str();
  c->add_option("--V", o->speeds, "impact speed (m/s): value, list or range")
      ->capture_default_str();
  c->add_option("--sigma", o->sigma, "diameter (m)")->capture_default_str();
  c->add_option("--density", o->density, "material density (kg/m^3)")->capture_default_str();
  auto* mass_option = c->add_option("--mass", o->mass, "particle mass (kg); default rho pi sigma^3/6");
  c->add_option("--K", o->stiffness, "Hertz stiffness K (Pa m^(1/2))")->capture_default_str();
  c->add_option("--kn", o->k_n, "linear stiffness k_n (kg/s^2)")->capture_default_str();
  c->add_option("--gamma-n", o->gamma_n, "linear damping gamma_n (1/s)")->capture_default_str();
  c->add_option("--V0", o->v0, "reference speed of G_n (m/s)")->capture_default_str();
  c->add_option("--end", o->end, "overlap (delta = 0) | force (F = 0)")->capture_default_str();
  c->add_flag("--wall", o->wall, "sphere on an immovable wall: reduced mass m instead of m/2");
  c->add_flag("--curve", o->curve, "print the force-time curve of the last speed");
  c->add_flag("--json", o->json, "machine-readable output");
  c->callback([o, mass_option]() {
    check_option(o->sigma, "--sigma", kMinDiameter, kMaxDiameter);
    check_option(o->density, "--density", kMinDensity, kMaxDensity);
    const bool mass_given = mass_option->count() > 0;
    if (mass_given) check_option(o->mass, "--mass", 0.0, 1e15, true);
    check_option(o->stiffness, "--K", 0.0, kMaxStiffness, true);
    check_option(o->k_n, "--kn", 0.0, kMaxStiffness, true);
    check_option(o->gamma_n, "--gamma-n", 0.0, 1e12);
    check_option(o->v0, "--V0", kMinSpeed, kMaxSpeed);
    const double m = mass_given ? o->mass : th::sphere_mass(o->density, o->sigma);
    const double mu = o->wall ? m : 0.5 * m;
    th::ContactOptions options;
    if (o->end == "overlap") {
      options.end = th::EndOfContact::overlap_zero;
    } else if (o->end == "force") {
      options.end = th::EndOfContact::force_zero;
    } else {
      throw std::invalid_argument("--end '" + o->end + "': use overlap or force");
    }
    options.record_curve = o->curve;
    th::NormalForceLaw law;
    Table t;
    t.quantity = "contact";
    t.parameters = {{"law", o->law}, {"mass", m}, {"reduced_mass", mu}, {"end", o->end}};
    if (o->law == "hertz") {
      law = th::hertz_law(o->stiffness);
      t.equation = "F = K delta^(3/2); T_c = 3.2181 (mu/K)^(2/5) V^(-1/5)";
      t.source = "Hertz; SPEC.md 2";
      t.parameters["K"] = o->stiffness;
    } else if (o->law == "damped-hertz") {
      th::HertzDampingCoefficient g;
      g.reference_speed = o->v0;
      law = th::damped_hertz_law(o->stiffness, g);
      t.equation =
          "F = K delta^(3/2) + G_n(V) d(delta)/dt, G_n = 1.36 (V/V0)^0.6 + 0.063 (V/V0)^2.8";
      t.source = "Zamankhan et al. 2002 Sec. II B";
      t.parameters["K"] = o->stiffness;
      t.parameters["V0"] = o->v0;
    } else if (o->law == "kelvin") {
      law = th::linear_kelvin_law(o->k_n, 0.5 * m * o->gamma_n);
      t.equation =
          "F = k_n delta + (1/2) m gamma_n d(delta)/dt; t_c = pi (2k_n/m - gamma_n^2/4)^(-1/2)";
      t.source = "Zamankhan et al. 2002 Eq. 12 (Haff & Werner)";
      t.parameters["k_n"] = o->k_n;
      t.parameters["gamma_n"] = o->gamma_n;
    } else {
      throw std::invalid_argument("--law '" + o->law + "': use hertz, damped-hertz or kelvin");
    }
    t.inputs = {"V"};
    t.columns = {"V",          "t_c_ode",  "e_ode",        "F_peak_ode", "delta_max_ode",
                 "t_c_closed", "e_closed", "F_peak_closed"};
    th::ContactResult last;
    for (double v : parse_values(o->speeds, "--V")) {
      check_option(v, "--V", kMinSpeed, kMaxSpeed);
      // Closed forms first: an over-damped Kelvin contact is reported before any integration.
      double tc = kNaN, e = kNaN, f = kNaN;
      if (o->law == "hertz") {
        const auto h = th::hertz_impact(mu, o->stiffness, v);
        tc = h.contact_time;
        e = 1.0;
        f = h.peak_force;
      } else if (o->law == "kelvin" && options.end == th::EndOfContact::overlap_zero) {
        const auto k = o->wall ? th::kelvin_closed_form(mu, o->k_n, 0.5 * m * o->gamma_n)
                               : th::linear_spring_dashpot(o->k_n, o->gamma_n, m);
        tc = k.contact_time;
        e = k.restitution;
      }
      last = th::integrate_contact(law, mu, v, options);
      t.rows.push_back(
          {v, last.contact_time, last.restitution, last.peak_force, last.max_overlap, tc, e, f});
    }
    t.notes.push_back("closed-form columns are NaN where no closed form exists");
    print_table(t, o->json, std::cout);
    if (o->curve) {
      Table curve;
      curve.quantity = "contact force-time curve";
      curve.equation = t.equation;
      curve.source = t.source;
      curve.columns = {"t", "delta", "delta_dot", "F"};
      for (const auto& s : last.curve)
        curve.rows.push_back({s.time, s.overlap, s.overlap_rate, s.force});
      print_table(curve, o->json, std::cout);
    }
  });
}

void add_cooling(CLI::App* theory) {
  struct Options {
    std::string times = "0:10:1";
    double phi = 0.2, e = 0.9, theta0 = 1.0, sigma = 1.0;
    bool no_sonine = false, json = false;
    ClosureOptions closure;
  };
  auto o = std::make_shared<Options>();
  auto* c = theory->add_subcommand(
      "cooling",
      "Homogeneous cooling (THEORY.md 1.7): Haff's law theta(t) = theta0/(1 + t/t0)^2, t0 = "
      "2/zeta(theta0), Enskog cooling rate zeta = (8/sqrt(pi))(1-e^2) phi g0 sqrt(theta)/sigma "
      "(1 + 3a2/16), a2 = 16(1-e)(1-2e^2)/(81-17e+30e^2(1-e)) (Haff 1983; Garzo & Dufty 1999; "
      "van Noije & Ernst 1998). Units: theta in m^2/s^2 (T/m), sigma in m, t in s.");
  c->add_option("--t", o->times, "times (s): value, list or range")->capture_default_str();
  c->add_option("--phi", o->phi, "solid fraction")->capture_default_str();
  c->add_option("--e", o->e, "normal restitution in (0, 1]")->capture_default_str();
  c->add_option("--T0", o->theta0, "initial temperature theta0 = T/m (m^2/s^2)")
      ->capture_default_str();
  c->add_option("--sigma", o->sigma, "diameter (m)")->capture_default_str();
  c->add_flag("--no-sonine", o->no_sonine, "drop the a2 correction (Maxwellian rate)");
  o->closure.add(c);
  c->add_flag("--json", o->json, "machine-readable output");
  c->callback([o]() {
    const auto closure = o->closure.closure();
    check_restitution(o->e, false);
    const double chi = checked_chi(closure, o->phi);
    check_option(o->theta0, "--T0", 0.0, 1e8, true);  // thermal speeds up to 1e4 m/s
    check_option(o->sigma, "--sigma", kMinDiameter, kMaxDiameter);
    Table t;
    t.quantity = "cooling";
    t.equation = "theta(t) = theta0/(1 + t/t0)^2, t0 = 2/zeta(theta0)";
    t.source = "Haff 1983; Enskog cooling rate (Garzo & Dufty 1999), THEORY.md 1.7";
    t.parameters = {
        {"phi", o->phi},     {"e", o->e},
        {"g0", chi},         {"theta0", o->theta0},
        {"sigma", o->sigma}, {"sonine_a2", o->no_sonine ? 0.0 : th::hcs_sonine_a2(o->e)}};
    t.inputs = {"t"};
    t.columns = {"t", "theta", "theta/theta0", "zeta", "collisions_per_particle", "t0"};
    for (double time : parse_values(o->times, "--t")) {
      check_option(time, "--t", 0.0, 1e12);  // seconds: beyond 1e4 years of cooling
      const auto h = th::haff_cooling(o->phi, o->e, chi, o->theta0, o->sigma, time, !o->no_sonine);
      t.rows.push_back({time, h.temperature, h.temperature / o->theta0, h.cooling_rate,
                        h.collisions_per_particle, h.haff_time});
    }
    print_table(t, o->json, std::cout);
  });
}

}  // namespace

void add_theory_command(CLI::App& app) {
  auto* theory = app.add_subcommand(
      "theory",
      "Kinetic-theory predictions (theory/): temperature, stresses, diffusion, mixture, mixing, "
      "drift-diffusion, contact, cooling. `granular theory <quantity> --help` names the equation "
      "and its source.");
  theory->require_subcommand(1);
  for (const compare::Quantity& q : compare::point_quantities()) add_point_quantity(theory, q);
  add_mixing(theory);
  add_drift_diffusion(theory);
  add_contact(theory);
  add_cooling(theory);
}

}  // namespace granular::cli
