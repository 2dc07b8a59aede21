/// @file theory_command.cpp
/// `granular theory <quantity> [options] [--json]`: kinetic-theory predictions from theory/.
/// Quantities: temperature, stresses, diffusion, mixture, mixing, drift-diffusion, contact,
/// cooling. Each prints one value, or a table over a range (`--phi 0.1:0.55:0.05`, `--e 0.8,0.9`),
/// and
/// `--json` prints the same as machine-readable JSON. Bad input throws std::invalid_argument and a
/// solver that fails throws std::runtime_error; main.cpp turns both into exit code 2.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "compare/cli/commands.hpp"
#include "compare/theory_quantities.hpp"

namespace granular::cli {
namespace {

using nlohmann::json;
using compare::number_text;

/// A result table, printed as one bare value (one row, one result column), an aligned text
/// table, or JSON.
void print_table(const compare::QuantityTable& t, bool as_json, std::ostream& out) {
  if (as_json) {
    json j;
    j["quantity"] = t.quantity;
    j["equation"] = t.equation;
    j["source"] = t.source;
    json parameters = json::object();
    for (const auto& p : t.parameters) {
      if (p.is_count)
        parameters[p.name] = static_cast<long>(p.number);
      else if (p.is_number)
        parameters[p.name] = p.number;
      else
        parameters[p.name] = p.text;
    }
    j["parameters"] = parameters;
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

/// `granular theory <name>` of a quantity of the shared table (compare/theory_quantities.hpp):
/// its options as the table gives them, the row options (--phi, --e, --z, --V, --t) as value,
/// list or range with one row for every combination (in the order the options are listed), and
/// the printed tables.
void add_quantity(CLI::App* theory, const compare::Quantity& q) {
  using Kind = compare::QuantityOption::Kind;
  struct Options {
    std::map<std::string, std::string> text;  // kSweep, kList, kChoice and kText options
    std::map<std::string, double> numbers;
    std::map<std::string, char> flags;        // char: std::map<.., bool> has no bool& to bind
    std::map<std::string, CLI::Option*> given;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* c = theory->add_subcommand(q.name, q.help);
  for (const compare::QuantityOption& opt : q.options) {
    const std::string flag = "--" + opt.name;
    CLI::Option* added = nullptr;
    switch (opt.kind) {
      case Kind::kFlag:
        o->flags[opt.name] = 0;
        added = c->add_flag(flag, o->flags[opt.name], opt.help);
        break;
      case Kind::kNumber:
        o->numbers[opt.name] = opt.default_text.empty() ? compare::kNotGiven : std::stod(opt.default_text);
        added = c->add_option(flag, o->numbers[opt.name], opt.help);
        break;
      default:
        o->text[opt.name] = opt.default_text;
        added = c->add_option(flag, o->text[opt.name], opt.help);
    }
    o->given[opt.name] = added;
    if (opt.required || (opt.kind == Kind::kSweep && opt.default_text.empty()))
      added->required();
    else if (!opt.default_text.empty())
      added->capture_default_str();
  }
  c->add_flag("--json", o->json, "machine-readable output");
  c->callback([o, &q]() {
    compare::QuantityArgs a;
    std::vector<std::vector<double>> sweeps;
    for (const compare::QuantityOption& opt : q.options) {
      const bool given = o->given.at(opt.name)->count() > 0;
      switch (opt.kind) {
        case Kind::kSweep:
          sweeps.push_back(compare::parse_values(o->text.at(opt.name), "--" + opt.name));
          break;
        case Kind::kList:
          a.lists[opt.name] = compare::parse_values(o->text.at(opt.name), "--" + opt.name);
          break;
        case Kind::kNumber:
          // Given-ness comes from the command line, not from a NaN default (--T nan is an error).
          if (given || !opt.default_text.empty()) a.numbers[opt.name] = o->numbers.at(opt.name);
          break;
        case Kind::kChoice:
          a.choices[opt.name] = o->text.at(opt.name);
          break;
        case Kind::kText:
          if (given) a.choices[opt.name] = o->text.at(opt.name);
          break;
        case Kind::kFlag:
          a.flags[opt.name] = o->flags.at(opt.name) != 0;
          break;
      }
    }
    // Every combination, the first row option outermost.
    std::vector<std::vector<double>> points(1);
    for (const auto& values : sweeps) {
      std::vector<std::vector<double>> next;
      for (const auto& p : points)
        for (double v : values) {
          next.push_back(p);
          next.back().push_back(v);
        }
      points = std::move(next);
    }
    if (!sweeps.empty()) a.points = std::move(points);
    const compare::QuantityTable r = q.evaluate(a);
    print_table(r, o->json, std::cout);
    for (const compare::QuantityTable& more : r.more) print_table(more, o->json, std::cout);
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
  for (const compare::Quantity& q : compare::theory_quantities()) add_quantity(theory, q);
}

}  // namespace granular::cli
