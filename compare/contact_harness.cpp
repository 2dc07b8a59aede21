/// @file contact_harness.cpp
#include "compare/contact_harness.hpp"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "sim/core/error.hpp"

namespace granular::compare {
namespace {

using Kind = ContactOption::Kind;
using Setup = dem::BinaryCollisionSetup;

ContactOption number(std::string name, std::string help, std::string key,
                     std::function<double&(Setup&)> field, bool show_default = true) {
  ContactOption o;
  o.name = std::move(name);
  o.help = std::move(help);
  o.key = std::move(key);
  o.number = std::move(field);
  o.show_default = show_default;
  return o;
}
ContactOption text(std::string name, std::string help, std::string key, std::function<std::string&(Setup&)> field) {
  ContactOption o;
  o.name = std::move(name);
  o.kind = Kind::kText;
  o.help = std::move(help);
  o.key = std::move(key);
  o.text = std::move(field);
  return o;
}

std::vector<ContactOption> make_options() {
  return {
      text("normal", "linear | hertz", "dem.normal_model", [](Setup& s) -> std::string& { return s.params.normal_model; }),
      text("tangential", "none | viscous_coulomb | eq20 | mindlin", "dem.tangential_model",
           [](Setup& s) -> std::string& { return s.params.tangential_model; }),
      text("integrator", "verlet | dopri5", "dem.integrator", [](Setup& s) -> std::string& { return s.params.integrator; }),
      number("speed", "relative normal impact speed [m/s]", "normal_speed", [](Setup& s) -> double& { return s.normal_speed; }),
      number("tangential-speed", "relative tangential speed [m/s]", "tangential_speed",
             [](Setup& s) -> double& { return s.tangential_speed; }, false),
      number("spin", "initial spin omega_y of sphere 0 [1/s]", "spin", [](Setup& s) -> double& { return s.spin; }, false),
      [] {
        ContactOption o;
        o.name = "wall";
        o.kind = Kind::kFlag;
        o.help = "sphere against a fixed plane instead of two spheres";
        o.flag = [](Setup& s) -> bool& { return s.wall; };
        return o;
      }(),
      number("wall-stiffness-factor", "sphere-plane stiffness / sphere-sphere stiffness", "wall_stiffness_factor",
             [](Setup& s) -> double& { return s.wall_stiffness_factor; }),
      number("diameter", "sphere diameter [m]", "diameter", [](Setup& s) -> double& { return s.diameter; }),
      number("density", "material density [kg/m^3]", "density", [](Setup& s) -> double& { return s.density; }),
      number("kn", "linear k_n [kg/s^2]", "dem.kn", [](Setup& s) -> double& { return s.params.kn; }),
      number("gamma-n", "linear gamma_n [1/s]", "dem.gamma_n", [](Setup& s) -> double& { return s.params.gamma_n; }),
      number("gamma-s", "Thompson-Grest gamma_s [1/s]", "dem.gamma_s", [](Setup& s) -> double& { return s.params.gamma_s; }),
      number("hertz-kn", "Hertz K_n [Pa m^(1/2)]", "dem.hertz_kn", [](Setup& s) -> double& { return s.params.hertz_kn; }),
      text("hertz-damping", "impact_velocity (G_n(V), paper) | restitution (constant e, LAMMPS tsuji)",
           "dem.hertz_damping", [](Setup& s) -> std::string& { return s.params.hertz_damping; }),
      number("restitution", "e of --hertz-damping restitution", "dem.restitution",
             [](Setup& s) -> double& { return s.params.restitution; }),
      number("gn-a1", "G_n a1 [kg/s]", "dem.hertz_gn_a1", [](Setup& s) -> double& { return s.params.hertz_gn_a1; }),
      number("gn-p1", "G_n exponent p1", "dem.hertz_gn_p1", [](Setup& s) -> double& { return s.params.hertz_gn_p1; }),
      number("gn-a2", "G_n a2 [kg/s]", "dem.hertz_gn_a2", [](Setup& s) -> double& { return s.params.hertz_gn_a2; }),
      number("gn-p2", "G_n exponent p2", "dem.hertz_gn_p2", [](Setup& s) -> double& { return s.params.hertz_gn_p2; }),
      number("gn-v0", "G_n reference speed V0 [m/s]", "dem.hertz_gn_v0", [](Setup& s) -> double& { return s.params.hertz_gn_v0; }),
      number("mu", "Coulomb friction coefficient", "dem.mu", [](Setup& s) -> double& { return s.params.mu; }, false),
      number("poisson", "Poisson ratio (Mindlin k_t)", "dem.poisson_ratio",
             [](Setup& s) -> double& { return s.params.poisson_ratio; }),
      number("dt", "time step [s] (default t_c/dt-fraction)", "dem.dt", [](Setup& s) -> double& { return s.params.dt; }, false),
      number("dt-fraction", "dt = t_c / this", "dem.dt_fraction_of_tc",
             [](Setup& s) -> double& { return s.params.dt_fraction_of_tc; }),
      number("rtol", "adaptive Dormand-Prince relative tolerance (0: fixed dt)", "dem.rtol",
             [](Setup& s) -> double& { return s.params.rtol; }, false),
      number("atol", "adaptive absolute tolerance (reduced units)", "dem.atol",
             [](Setup& s) -> double& { return s.params.atol; }, false),
  };
}

}  // namespace

const std::vector<ContactOption>& contact_options() {
  static const std::vector<ContactOption> options = make_options();
  return options;
}

dem::BinaryCollisionSetup default_contact_setup() {
  dem::BinaryCollisionSetup s;
  s.params.rtol = 0.0;  // fixed steps unless --rtol is given
  return s;
}

dem::BinaryCollisionResult simulate_contact(const dem::BinaryCollisionSetup& setup) {
  try {
    return dem::simulate_binary_collision(setup);
  } catch (const core::SceneError& e) {
    for (const ContactOption& o : contact_options()) {
      if (o.key != e.key()) continue;
      const std::string prefix = "scene key '" + e.key() + "'";
      std::string message = e.what();
      if (message.rfind(prefix, 0) == 0) message.replace(0, prefix.size(), "option --" + o.name);
      throw std::invalid_argument(message);
    }
    throw;
  }
}

std::string contact_json(const dem::BinaryCollisionResult& r, const dem::BinaryCollisionSetup& s,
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

std::string contact_csv(const dem::BinaryCollisionResult& r) {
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

}  // namespace granular::compare
