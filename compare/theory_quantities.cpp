/// @file theory_quantities.cpp
#include "compare/theory_quantities.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "theory/diffusion.hpp"
#include "theory/gaussian_closure.hpp"
#include "theory/mixture.hpp"
#include "theory/radial_distribution.hpp"
#include "theory/simple_shear.hpp"

namespace granular::compare {
namespace {

namespace th = granular::theory;
using Kind = QuantityOption::Kind;

enum class ShearModel { lsjc, gd99, gaussian };

ShearModel parse_model(const std::string& name) {
  if (name == "lsjc") return ShearModel::lsjc;
  if (name == "gd99") return ShearModel::gd99;
  if (name == "gaussian") return ShearModel::gaussian;
  throw std::invalid_argument("--model '" + name + "': use lsjc, gd99 or gaussian");
}

/// T* and the gradient temperature T*_yy (= T* for the isotropic NS theories).
std::pair<double, double> shear_temperatures(ShearModel m, double phi, double e, double chi) {
  switch (m) {
    case ShearModel::lsjc: {
      const double t = th::lsjc_temperature(phi, e, chi);
      return {t, t};
    }
    case ShearModel::gd99: {
      const double t = th::gd99_temperature(phi, e, chi);
      return {t, t};
    }
    case ShearModel::gaussian: {
      const auto r = th::gaussian_closure_simple_shear(phi, e, chi);
      return {r.t_star, r.temperature.yy};
    }
  }
  return {kNotGiven, kNotGiven};
}

// ---- options shared by the quantities ------------------------------------------------------

QuantityOption phi_option() {
  return {"phi", Kind::kPoint, "solid fraction: value, list a,b or range start:stop:step", "", {}};
}
QuantityOption e_option(const std::string& range) {
  return {"e", Kind::kPoint, "normal restitution in " + range + ": value, list or range", "0.93", {}};
}
QuantityOption model_option(const std::string& help, const std::string& fallback,
                            std::vector<std::string> choices) {
  return {"model", Kind::kChoice, help, fallback, std::move(choices)};
}
std::vector<QuantityOption> closure_options() {
  std::string names;
  for (const auto& n : th::g0_model_names()) names += (names.empty() ? "" : ", ") + n;
  return {{"g0", Kind::kChoice, "pair distribution at contact g0(phi): " + names, "carnahan-starling",
           th::g0_model_names()},
          {"phi-max", Kind::kNumber,
           "packing parameter of the g0 closure (phi_max, phi_c or phi_m; default: the closure's "
           "own, seed 0.65)",
           "", {}}};
}
std::vector<QuantityOption> with_closure(std::vector<QuantityOption> o) {
  for (auto& c : closure_options()) o.push_back(std::move(c));
  return o;
}

th::RadialDistribution closure_of(const QuantityArgs& a) {
  double phi_max = kNotGiven;
  if (const auto it = a.numbers.find("phi-max"); it != a.numbers.end()) {
    // NaN is the "closure's own" default: a given --phi-max must be a real packing fraction.
    check_option(it->second, "--phi-max", 0.0, 1.0, true, false);
    phi_max = it->second;
  }
  return {th::parse_g0_model(a.choices.at("g0")), phi_max};
}

/// A given temperature option (--T, --Tz): checked, or NaN when absent.
double given_temperature(const QuantityArgs& a, const std::string& name) {
  const auto it = a.numbers.find(name);
  if (it == a.numbers.end()) return kNotGiven;
  check_option(it->second, "--" + name, 0.0, kMaxReducedTemperature, true, false);
  return it->second;
}

// ---- the quantities --------------------------------------------------------------------------

QuantityTable temperature(const QuantityArgs& a) {
  const auto closure = closure_of(a);
  const std::string& model = a.choices.at("model");
  QuantityTable t;
  t.quantity = "temperature";
  t.equation = "T* = theta/(sigma gamma_dot)^2 in steady unbounded simple shear";
  t.source = "LSJC 1984 (f2/f5); Garzo & Dufty 1999 (NS order); Gaussian closure (THEORY.md 1.5)";
  t.parameters = {{"g0", th::g0_model_name(closure.model)}, {"model", model}};
  t.inputs = {"phi", "e", "g0"};
  t.columns = t.inputs;
  const bool all = model == "all";
  if (!all) parse_model(model);
  if (all || model == "lsjc") t.columns.push_back("T*_LSJC");
  if (all || model == "gd99") t.columns.push_back("T*_GD99");
  if (all || model == "gaussian") t.columns.push_back("T*_gaussian");
  for (const auto& [phi, e] : a.points) {
    check_restitution(e, true);
    const double chi = checked_chi(closure, phi);
    std::vector<double> row = {phi, e, chi};
    if (all || model == "lsjc") row.push_back(th::lsjc_temperature(phi, e, chi));
    if (all || model == "gd99") row.push_back(th::gd99_temperature(phi, e, chi));
    if (all || model == "gaussian") row.push_back(th::gaussian_closure_simple_shear(phi, e, chi).t_star);
    check_finite_row(row, t.columns);
    t.rows.push_back(std::move(row));
  }
  return t;
}

QuantityTable stresses(const QuantityArgs& a) {
  const auto closure = closure_of(a);
  const ShearModel model = parse_model(a.choices.at("model"));
  QuantityTable t;
  t.quantity = "stresses";
  t.inputs = {"phi", "e", "g0"};
  t.parameters = {{"g0", th::g0_model_name(closure.model)}, {"model", a.choices.at("model")}};
  if (model == ShearModel::gaussian) {
    t.equation = "C_xx = 2 gamma_dot P^k_xy, C_yy = C_zz = 0, C_xy = gamma_dot P^k_yy (Gaussian f)";
    t.source = "Enskog + anisotropic Gaussian closure (Lutsko 2004 method), THEORY.md 1.5";
    t.columns = {"phi",  "e",    "g0",    "T*", "Txx/T", "Tyy/T", "Tzz/T", "P*xx",
                 "P*yy", "P*zz", "-P*xy", "p*", "mu",    "N1*",   "N2*"};
  } else {
    t.equation = model == ShearModel::lsjc ? "p* = f1 f2/f5, -P*_xy = f2^1.5/f5^0.5"
                                           : "p* = phi T* p*_GD, -P*_xy = (5 sqrt(pi)/96) eta* sqrt(T*)";
    t.source = model == ShearModel::lsjc ? "Lun, Savage, Jeffrey & Chepurniy 1984" : "Garzo & Dufty 1999";
    t.columns = {"phi", "e", "g0", "T*", "p*", "-P*xy", "mu"};
  }
  for (const auto& [phi, e] : a.points) {
    check_restitution(e, true);
    const double chi = checked_chi(closure, phi);
    if (model == ShearModel::gaussian) {
      const auto r = th::gaussian_closure_simple_shear(phi, e, chi);
      t.rows.push_back({phi, e, chi, r.t_star, r.temperature.xx / r.t_star, r.temperature.yy / r.t_star,
                        r.temperature.zz / r.t_star, r.stress.xx, r.stress.yy, r.stress.zz, -r.stress.xy,
                        r.pressure, r.friction, r.normal_stress_difference_1, r.normal_stress_difference_2});
    } else {
      const auto s = model == ShearModel::lsjc ? th::lsjc_simple_shear(phi, e, chi)
                                               : th::gd99_simple_shear(phi, e, chi);
      t.rows.push_back({phi, e, chi, s.t_star, s.pressure, s.shear_stress, s.friction});
    }
    check_finite_row(t.rows.back(), t.columns);
  }
  return t;
}

QuantityTable diffusion(const QuantityArgs& a) {
  // Given-ness comes from the arguments, not from a NaN value (--T nan is an error).
  const double given_t = given_temperature(a, "T");
  const double given_tz = given_temperature(a, "Tz");
  const bool given = a.numbers.count("T") > 0;
  const auto closure = closure_of(a);
  QuantityTable t;
  t.quantity = "diffusion";
  t.equation = "D* = sqrt(pi) T*^(1/2)/[8(1+e) phi g0]; D/(sigma sqrt(theta)) forms";
  t.source = "Zamankhan et al. 2002 (after Eq. 16); Enskog tracer theory, THEORY.md 1.6";
  t.parameters = {{"g0", th::g0_model_name(closure.model)},
                  {"model", given ? "given T*" : a.choices.at("model")}};
  t.inputs = {"phi", "e", "g0", "T*", "Tz*"};
  t.columns = {"phi", "e",    "g0",           "T*",        "Tz*",     "D*",
               "Dz*", "Dyy*", "D_steady_hat", "D_hcs_hat", "D_ce_hat"};
  const ShearModel model = parse_model(a.choices.at("model"));
  for (const auto& [phi, e] : a.points) {
    check_restitution(e, !given);
    const double chi = checked_chi(closure, phi);
    auto [temperature, gradient] = given ? std::pair{given_t, given_t} : shear_temperatures(model, phi, e, chi);
    if (a.numbers.count("Tz") > 0) gradient = given_tz;
    t.rows.push_back({phi, e, chi, temperature, gradient, th::self_diffusion_shear(phi, e, chi, temperature),
                      th::self_diffusion_lateral_seed(phi, e, chi, gradient),
                      th::self_diffusion_gradient_grad(phi, e, chi, temperature, gradient),
                      th::self_diffusion_steady_reduced(phi, e, chi), th::self_diffusion_hcs_reduced(phi, e, chi),
                      th::self_diffusion_chapman_enskog_reduced(phi, chi)});
    check_finite_row(t.rows.back(), t.columns);
  }
  return t;
}

QuantityTable mixture(const QuantityArgs& a) {
  const double given_t = given_temperature(a, "T");
  const bool given = a.numbers.count("T") > 0;
  const auto closure = closure_of(a);
  QuantityTable t;
  t.quantity = "mixture";
  t.equation = "rho u* = -[D* d rho/dz* + rho D_T* d ln T*/dz* + B* d(rho U*)/dz*]";
  t.source = "Zamankhan et al. 2002 Eqs. 21-24, A14-A17; reconstruction theory/MIXTURE_NOTE.md";
  t.parameters = {{"g0", th::g0_model_name(closure.model)},
                  {"model", given ? "given T*" : a.choices.at("model")}};
  t.inputs = {"phi", "e", "g0", "T*"};
  t.columns = {"phi", "e", "g0", "T*", "D*", "D_T*", "B*", "U*", "D*+B*U*", "nu_D/gamma_dot"};
  const ShearModel model = parse_model(a.choices.at("model"));
  for (const auto& [phi, e] : a.points) {
    check_restitution(e, !given);
    const double chi = checked_chi(closure, phi);
    const double temperature = given ? given_t : shear_temperatures(model, phi, e, chi).first;
    const auto m = th::binary_mixture_coefficients(phi, e, chi, temperature);
    t.rows.push_back({phi, e, chi, temperature, m.self_diffusion, m.thermal_diffusion, m.mobility, m.potential,
                      m.effective_diffusion, m.drag_frequency});
    check_finite_row(t.rows.back(), t.columns);
  }
  return t;
}

std::vector<Quantity> make_quantities() {
  std::vector<Quantity> q;
  q.push_back({"temperature",
               "Steady T* = theta/(sigma gamma_dot)^2 of unbounded simple shear of smooth inelastic "
               "spheres. lsjc: T* = f2/f5 of Lun, Savage, Jeffrey & Chepurniy (1984) (stand-in for the "
               "paper's Eq. 15; THEORY.md 1.2); gd99: NS order with Garzo & Dufty (1999) coefficients, "
               "T* = 5 pi eta*/[1152(1-e^2) phi^2 g0 (1+3c*/32)] (THEORY.md 1.3); gaussian: anisotropic "
               "Gaussian closure of the Enskog moment equations (Lutsko 2004 method, THEORY.md 1.5).",
               with_closure({phi_option(), e_option("(0, 1)"),
                             model_option("lsjc | gd99 | gaussian | all", "all",
                                          {"lsjc", "gd99", "gaussian", "all"})}),
               temperature});
  q.push_back({"stresses",
               "Stress tensor of steady unbounded simple shear, P* = P/(rho_p sigma^2 gamma_dot^2), axes x "
               "flow, y gradient (the paper's z), z vorticity. gaussian (default): Gaussian closure of the "
               "Enskog second-moment equations (THEORY.md 1.5): T*, T_ii/T, P*_ij, N1* = P_xx - P_yy, "
               "N2* = P_yy - P_zz, mu = -P_xy/p. lsjc / gd99: isotropic NS-order p* = f1 f2/f5 and "
               "-P*_xy = f2^(3/2)/f5^(1/2) (LSJC 1984), or the Garzo-Dufty 1999 equivalents.",
               with_closure({phi_option(), e_option("(0, 1)"),
                             model_option("gaussian | lsjc | gd99", "gaussian", {"gaussian", "lsjc", "gd99"})}),
               stresses});
  q.push_back({"diffusion",
               "Self-diffusion of smooth inelastic spheres (THEORY.md 1.6). D* = sqrt(pi) T*^(1/2)/"
               "[8(1+e) phi g0] (the paper's steady-shear form, after Eq. 16); D_z* the same with the "
               "gradient temperature T_z*; D_yy* = sqrt(pi) T_yy*/[8(1+e) phi g0 sqrt(T*)] (Grad tracer); "
               "and D/(sigma sqrt(theta)) for the steady state, the homogeneous cooling state "
               "sqrt(pi)/[4(1+e)^2 phi g0] and the elastic Chapman-Enskog limit sqrt(pi)/(16 phi g0). "
               "T* and T_z* come from --model or are given with --T/--Tz.",
               with_closure({phi_option(), e_option("(0, 1]"),
                             model_option("T* from gaussian | lsjc | gd99 (ignored with --T)", "gaussian",
                                          {"gaussian", "lsjc", "gd99"}),
                             {"T", Kind::kNumber, "given T* instead of a model (allows e = 1)", "", {}},
                             {"Tz", Kind::kNumber, "given gradient temperature T_z* (default: T*, or the model's)",
                              "", {}}}),
               diffusion});
  q.push_back({"mixture",
               "Binary colour mixture, gradient direction (the paper's Appendix A14-A17, reconstructed in "
               "theory/MIXTURE_NOTE.md): rho u* = -[D* d rho/dz* + rho D_T* d lnT*/dz* + B* d(rho U*)/dz*] "
               "with D* = sqrt(pi) T*^(1/2)/[8(1+e) phi g0], D_T* = D*[1 + 2(1+e) phi g0], "
               "B* = D*/T*, U* = -T*(1-e)[5 + 4(1+e) phi g0]/[3(3-e)] (13-moment, revised Enskog).",
               with_closure({phi_option(), e_option("(0, 1]"),
                             model_option("T* from lsjc | gd99 | gaussian (ignored with --T)", "lsjc",
                                          {"lsjc", "gd99", "gaussian"}),
                             {"T", Kind::kNumber, "given local T* instead of a model", "", {}}}),
               mixture});
  return q;
}

}  // namespace

std::string number_text(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.10g", v);
  return buffer;
}

void check_option(double v, const std::string& option, double lo, double hi, bool open_lo, bool open_hi) {
  const bool ok = std::isfinite(v) && (open_lo ? v > lo : v >= lo) && (open_hi ? v < hi : v <= hi);
  if (!ok) {
    throw std::invalid_argument(option + " " + number_text(v) + " outside " + (open_lo ? "(" : "[") +
                                number_text(lo) + ", " + number_text(hi) + (open_hi ? ")" : "]"));
  }
}

void check_finite_row(const std::vector<double>& row, const std::vector<std::string>& columns) {
  for (std::size_t c = 0; c < row.size() && c < columns.size(); ++c) {
    if (!std::isfinite(row[c])) {
      throw std::runtime_error(columns[c] + " = " + number_text(row[c]) + " at phi " +
                               number_text(row[0]) + ": outside the range the theory can represent");
    }
  }
}

double checked_chi(const theory::RadialDistribution& closure, double phi) {
  const double limit = theory::g0_phi_limit(closure);
  if (!(phi >= kMinSolidFraction && phi < limit)) {
    throw std::invalid_argument("--phi " + number_text(phi) + " outside [" +
                                number_text(kMinSolidFraction) + ", " + number_text(limit) +
                                ") for the " + theory::g0_model_name(closure.model) + " g0 closure");
  }
  return theory::g0(closure, phi);
}

void check_restitution(double e, bool steady) {
  if (!(e > 0.0 && e <= 1.0)) throw std::invalid_argument("--e " + number_text(e) + " outside (0, 1]");
  if (steady && e == 1.0) {
    throw std::invalid_argument(
        "--e 1: elastic spheres have no steady state in unbounded shear (T* ~ 1/(1-e)); use e < 1");
  }
}

const std::vector<Quantity>& point_quantities() {
  static const std::vector<Quantity> q = make_quantities();
  return q;
}

const Quantity& point_quantity(const std::string& name) {
  std::string names;
  for (const Quantity& q : point_quantities()) {
    if (q.name == name) return q;
    names += (names.empty() ? "" : ", ") + q.name;
  }
  throw std::invalid_argument("no theory quantity '" + name + "': " + names);
}

}  // namespace granular::compare
