/// @file contact_command.cpp
/// `granular contact`: one binary collision (two spheres or a sphere on a wall) with the DEM
/// contact laws; prints contact time, peak force, restitution and the force-time curve as JSON
/// (default) or CSV. SI units throughout. See sim/dem/README.md. The options come from
/// compare/contact_harness.hpp, which the Python module's granular.contact shares.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "compare/cli/commands.hpp"
#include "compare/contact_harness.hpp"

namespace granular::cli {
namespace {

struct ContactArgs {
  dem::BinaryCollisionSetup setup = compare::default_contact_setup();
  std::string format = "json";
  std::string out;
  bool no_curve = false;
};

}  // namespace

void add_contact_command(CLI::App& app) {
  auto a = std::make_shared<ContactArgs>();
  CLI::App* cmd = app.add_subcommand(
      "contact", "Binary collision with the DEM contact laws: contact time, peak force, e, F(t)");
  for (const compare::ContactOption& o : compare::contact_options()) {
    const std::string flag = "--" + o.name;
    CLI::Option* added = nullptr;
    switch (o.kind) {
      case compare::ContactOption::Kind::kNumber:
        added = cmd->add_option(flag, o.number(a->setup), o.help);
        break;
      case compare::ContactOption::Kind::kText:
        added = cmd->add_option(flag, o.text(a->setup), o.help);
        break;
      case compare::ContactOption::Kind::kFlag:
        cmd->add_flag(flag, o.flag(a->setup), o.help);
        continue;
    }
    if (o.show_default) added->capture_default_str();
  }
  cmd->add_option("--format", a->format, "json | csv")->capture_default_str();
  cmd->add_option("--out", a->out, "write to this file instead of stdout");
  cmd->add_flag("--no-curve", a->no_curve, "omit the force-time curve");
  cmd->callback([a] {
    a->setup.record_curve = !a->no_curve;
    const auto r = compare::simulate_contact(a->setup);
    std::string text;
    if (a->format == "json") {
      text = compare::contact_json(r, a->setup, a->setup.record_curve);
    } else if (a->format == "csv") {
      text = compare::contact_csv(r);
    } else {
      throw CLI::ValidationError("--format", "must be json or csv");
    }
    if (a->out.empty()) {
      std::cout << text << "\n";
    } else {
      std::ofstream f(a->out);
      f << text << "\n";
      if (!f) throw std::runtime_error("cannot write " + a->out);
    }
  });
}

}  // namespace granular::cli
