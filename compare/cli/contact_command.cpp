/// @file contact_command.cpp
/// `granular contact`: one binary collision (two spheres or a sphere on a wall) with the DEM
/// contact laws; prints contact time, peak force, restitution and the force-time curve as JSON
/// (default) or CSV. SI units throughout. See sim/dem/README.md.
#include <CLI/CLI.hpp>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "compare/cli/commands.hpp"
#include "sim/core/error.hpp"
#include "sim/dem/binary_collision.hpp"

namespace granular::cli {
namespace {

struct ContactArgs {
  dem::BinaryCollisionSetup setup;
  std::string format = "json";
  std::string out;
  bool no_curve = false;
};

std::string to_json(const dem::BinaryCollisionResult& r, const dem::BinaryCollisionSetup& s,
                    bool curve) {
  nlohmann::json j;
  j["input"] = {{"normal_model", s.params.normal_model},
                {"hertz_damping", s.params.hertz_damping},
                {"restitution", s.params.restitution},
                {"tangential_model", s.params.tangential_model},
                {"integrator", s.params.integrator},
                {"wall", s.wall},
                {"diameter_m", s.diameter},
                {"density_kg_m3", s.density},
                {"normal_speed_m_s", s.normal_speed},
                {"tangential_speed_m_s", s.tangential_speed}};
  j["dt_s"] = r.dt;
  j["contact_time_s"] = std::isfinite(r.contact_time) ? nlohmann::json(r.contact_time) : nullptr;
  j["separated"] = r.separated;
  j["peak_force_N"] = r.peak_force;
  j["max_overlap_m"] = r.max_overlap;
  j["restitution"] = r.restitution;
  j["tangential_restitution"] = r.tangential_restitution;
  j["impact_damping_kg_s"] = r.impact_damping;
  j["mass_kg"] = r.mass;
  j["steps"] = r.steps;
  j["force_evaluations"] = r.force_evaluations;
  j["wall_seconds"] = r.wall_seconds;
  if (curve) {
    auto& c = j["curve"];
    for (const auto& p : r.curve)
      c.push_back({{"t", p.t}, {"delta", p.delta}, {"fn", p.fn},
                   {"fx", p.normal_force[0]}, {"fy", p.normal_force[1]}, {"fz", p.normal_force[2]}});
  }
  return j.dump(2);
}

std::string to_csv(const dem::BinaryCollisionResult& r) {
  std::ostringstream o;
  o.precision(10);
  o << "# contact_time_s=" << r.contact_time << " peak_force_N=" << r.peak_force
    << " restitution=" << r.restitution << " tangential_restitution=" << r.tangential_restitution
    << " dt_s=" << r.dt << " steps=" << r.steps << "\n";
  o << "t_s,delta_m,delta_dot_m_s,fn_N,fx_N,fy_N,fz_N,total_fx_N,total_fy_N,total_fz_N\n";
  for (const auto& p : r.curve)
    o << p.t << "," << p.delta << "," << p.delta_dot << "," << p.fn << "," << p.normal_force[0]
      << "," << p.normal_force[1] << "," << p.normal_force[2] << "," << p.force[0] << ","
      << p.force[1] << "," << p.force[2] << "\n";
  return o.str();
}

/// The option that sets each key checked by dem::simulate_binary_collision / validate_params.
const std::map<std::string, std::string>& option_of_key() {
  static const std::map<std::string, std::string> kOptions = {
      {"diameter", "--diameter"},
      {"density", "--density"},
      {"normal_speed", "--speed"},
      {"tangential_speed", "--tangential-speed"},
      {"spin", "--spin"},
      {"wall_stiffness_factor", "--wall-stiffness-factor"},
      {"dem.normal_model", "--normal"},
      {"dem.tangential_model", "--tangential"},
      {"dem.integrator", "--integrator"},
      {"dem.kn", "--kn"},
      {"dem.gamma_n", "--gamma-n"},
      {"dem.gamma_s", "--gamma-s"},
      {"dem.hertz_kn", "--hertz-kn"},
      {"dem.hertz_gn_a1", "--gn-a1"},
      {"dem.hertz_gn_p1", "--gn-p1"},
      {"dem.hertz_gn_a2", "--gn-a2"},
      {"dem.hertz_gn_p2", "--gn-p2"},
      {"dem.hertz_gn_v0", "--gn-v0"},
      {"dem.hertz_damping", "--hertz-damping"},
      {"dem.restitution", "--restitution"},
      {"dem.mu", "--mu"},
      {"dem.poisson_ratio", "--poisson"},
      {"dem.dt", "--dt"},
      {"dem.dt_fraction_of_tc", "--dt-fraction"},
      {"dem.rtol", "--rtol"},
      {"dem.atol", "--atol"},
  };
  return kOptions;
}

/// Runs the collision; an invalid input is reported under its command-line option
/// ("option --kn = -1: ...") rather than its scene key.
dem::BinaryCollisionResult simulate(const dem::BinaryCollisionSetup& setup) {
  try {
    return dem::simulate_binary_collision(setup);
  } catch (const core::SceneError& e) {
    const auto it = option_of_key().find(e.key());
    if (it == option_of_key().end()) throw;
    const std::string prefix = "scene key '" + e.key() + "'";
    std::string message = e.what();
    if (message.rfind(prefix, 0) == 0) message.replace(0, prefix.size(), "option " + it->second);
    throw std::invalid_argument(message);
  }
}

}  // namespace

void add_contact_command(CLI::App& app) {
  auto a = std::make_shared<ContactArgs>();
  auto& s = a->setup;
  auto& p = s.params;
  p.rtol = 0.0;  // fixed steps unless --rtol is given
  CLI::App* cmd = app.add_subcommand(
      "contact", "Binary collision with the DEM contact laws: contact time, peak force, e, F(t)");
  cmd->add_option("--normal", p.normal_model, "linear | hertz")->capture_default_str();
  cmd->add_option("--tangential", p.tangential_model, "none | viscous_coulomb | eq20 | mindlin")
      ->capture_default_str();
  cmd->add_option("--integrator", p.integrator, "verlet | dopri5")->capture_default_str();
  cmd->add_option("--speed", s.normal_speed, "relative normal impact speed [m/s]")
      ->capture_default_str();
  cmd->add_option("--tangential-speed", s.tangential_speed, "relative tangential speed [m/s]");
  cmd->add_option("--spin", s.spin, "initial spin omega_y of sphere 0 [1/s]");
  cmd->add_flag("--wall", s.wall, "sphere against a fixed plane instead of two spheres");
  cmd->add_option("--wall-stiffness-factor", s.wall_stiffness_factor,
                  "sphere-plane stiffness / sphere-sphere stiffness")->capture_default_str();
  cmd->add_option("--diameter", s.diameter, "sphere diameter [m]")->capture_default_str();
  cmd->add_option("--density", s.density, "material density [kg/m^3]")->capture_default_str();
  cmd->add_option("--kn", p.kn, "linear k_n [kg/s^2]")->capture_default_str();
  cmd->add_option("--gamma-n", p.gamma_n, "linear gamma_n [1/s]")->capture_default_str();
  cmd->add_option("--gamma-s", p.gamma_s, "Thompson-Grest gamma_s [1/s]")->capture_default_str();
  cmd->add_option("--hertz-kn", p.hertz_kn, "Hertz K_n [Pa m^(1/2)]")->capture_default_str();
  cmd->add_option("--hertz-damping", p.hertz_damping,
                  "impact_velocity (G_n(V), paper) | restitution (constant e, LAMMPS tsuji)")
      ->capture_default_str();
  cmd->add_option("--restitution", p.restitution, "e of --hertz-damping restitution")
      ->capture_default_str();
  cmd->add_option("--gn-a1", p.hertz_gn_a1, "G_n a1 [kg/s]")->capture_default_str();
  cmd->add_option("--gn-p1", p.hertz_gn_p1, "G_n exponent p1")->capture_default_str();
  cmd->add_option("--gn-a2", p.hertz_gn_a2, "G_n a2 [kg/s]")->capture_default_str();
  cmd->add_option("--gn-p2", p.hertz_gn_p2, "G_n exponent p2")->capture_default_str();
  cmd->add_option("--gn-v0", p.hertz_gn_v0, "G_n reference speed V0 [m/s]")->capture_default_str();
  cmd->add_option("--mu", p.mu, "Coulomb friction coefficient");
  cmd->add_option("--poisson", p.poisson_ratio, "Poisson ratio (Mindlin k_t)")->capture_default_str();
  cmd->add_option("--dt", p.dt, "time step [s] (default t_c/dt-fraction)");
  cmd->add_option("--dt-fraction", p.dt_fraction_of_tc, "dt = t_c / this")->capture_default_str();
  cmd->add_option("--rtol", p.rtol, "adaptive Dormand-Prince relative tolerance (0: fixed dt)");
  cmd->add_option("--atol", p.atol, "adaptive absolute tolerance (reduced units)");
  cmd->add_option("--format", a->format, "json | csv")->capture_default_str();
  cmd->add_option("--out", a->out, "write to this file instead of stdout");
  cmd->add_flag("--no-curve", a->no_curve, "omit the force-time curve");
  cmd->callback([a] {
    a->setup.record_curve = !a->no_curve;
    const auto r = simulate(a->setup);
    std::string text;
    if (a->format == "json") {
      text = to_json(r, a->setup, a->setup.record_curve);
    } else if (a->format == "csv") {
      text = to_csv(r);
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
