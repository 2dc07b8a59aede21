/// @file theory_quantities.cpp
#include "compare/theory_quantities.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "theory/contact.hpp"
#include "theory/cooling.hpp"
#include "theory/drift_diffusion.hpp"
#include "theory/mixing_series.hpp"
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
  return {"phi", Kind::kSweep, "solid fraction: value, list a,b or range start:stop:step", "", {}};
}
QuantityOption e_option(const std::string& range) {
  return {"e", Kind::kSweep, "normal restitution in " + range + ": value, list or range", "0.93", {}};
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
  t.set("g0", th::g0_model_name(closure.model));
  t.set("model", model);
  t.inputs = {"phi", "e", "g0"};
  t.columns = t.inputs;
  const bool all = model == "all";
  if (!all) parse_model(model);
  if (all || model == "lsjc") t.columns.push_back("T*_LSJC");
  if (all || model == "gd99") t.columns.push_back("T*_GD99");
  if (all || model == "gaussian") t.columns.push_back("T*_gaussian");
  for (const auto& point : a.points) {
    const double phi = point[0], e = point[1];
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
  t.set("g0", th::g0_model_name(closure.model));
  t.set("model", a.choices.at("model"));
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
  for (const auto& point : a.points) {
    const double phi = point[0], e = point[1];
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
  t.set("g0", th::g0_model_name(closure.model));
  t.set("model", given ? "given T*" : a.choices.at("model"));
  t.inputs = {"phi", "e", "g0", "T*", "Tz*"};
  t.columns = {"phi", "e",    "g0",           "T*",        "Tz*",     "D*",
               "Dz*", "Dyy*", "D_steady_hat", "D_hcs_hat", "D_ce_hat"};
  const ShearModel model = parse_model(a.choices.at("model"));
  for (const auto& point : a.points) {
    const double phi = point[0], e = point[1];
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
  t.set("g0", th::g0_model_name(closure.model));
  t.set("model", given ? "given T*" : a.choices.at("model"));
  t.inputs = {"phi", "e", "g0", "T*"};
  t.columns = {"phi", "e", "g0", "T*", "D*", "D_T*", "B*", "U*", "D*+B*U*", "nu_D/gamma_dot"};
  const ShearModel model = parse_model(a.choices.at("model"));
  for (const auto& point : a.points) {
    const double phi = point[0], e = point[1];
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


// ---- quantities of other inputs: mixing series, drift-diffusion, contact, cooling ----------

/// Scalar option bounds. The dimensionless ones are generous for granular matter; the
/// dimensional ones match the scene-file ranges (sim/core/scene.hpp, core::limits).
constexpr double kMaxReducedTime = 1e8;                    ///< t* = gamma_dot t, far beyond any run
constexpr double kMinDiameter = 1e-9, kMaxDiameter = 1e3;  ///< [m]
constexpr double kMinDensity = 1e-3, kMaxDensity = 1e6;    ///< [kg/m^3]
constexpr double kMinSpeed = 1e-6, kMaxSpeed = 1e4;        ///< [m/s]
constexpr double kMaxStiffness = 1e15;  ///< k_n [kg/s^2], K [Pa m^(1/2)]: far above steel

QuantityTable mixing(const QuantityArgs& a) {
  const std::string& geometry = a.choices.at("geometry");
  th::MixingGeometry g{};
  if (geometry == "walls") {
    g = th::MixingGeometry::no_flux_walls;
  } else if (geometry == "periodic") {
    g = th::MixingGeometry::periodic;
  } else {
    throw std::invalid_argument("--geometry '" + geometry + "': use walls or periodic");
  }
  const double t_star = a.numbers.at("t"), d_star = a.numbers.at("D"), sigma_star = a.numbers.at("sigma-star"),
               tolerance = a.numbers.at("tol");
  check_option(t_star, "--t", 0.0, kMaxReducedTime);
  check_option(d_star, "--D", 0.0, kMaxReducedTemperature, true);
  check_option(sigma_star, "--sigma-star", 0.0, 1.0, true, true);
  check_option(tolerance, "--tol", 0.0, 1.0, true, true);
  QuantityTable t;
  t.quantity = "mixing";
  t.equation = g == th::MixingGeometry::periodic
                   ? "Phi* = 1/2 + sum_odd (2/(n pi)) sin(2 n pi z*) exp(-4 pi^2 n^2 sigma*^2 D* t*)"
                   : "Phi* = 1/2 + sum_odd (2/(n pi)) sin(n pi z*) exp(-pi^2 n^2 sigma*^2 D* t*)";
  t.source = "Zamankhan et al. 2002 Eqs. 16-18; THEORY.md 1.8";
  t.set("geometry", geometry);
  t.set("t*", t_star);
  t.set("D*", d_star);
  t.set("sigma*", sigma_star);
  t.set("tolerance", tolerance);
  t.inputs = {"z*"};
  t.columns = {"z*", "Phi*", "error_bound", "terms"};
  for (const auto& point : a.points) {
    const double z = point[0];
    const auto r = th::fickian_mixing_fraction(g, z, t_star, d_star, sigma_star, tolerance);
    t.rows.push_back({z, r.value, r.error_bound, static_cast<double>(r.terms)});
  }
  return t;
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


QuantityTable drift_diffusion(const QuantityArgs& a) {
  th::DriftDiffusionProblem p;
  const double length = a.numbers.at("length"), wall_ratio = a.numbers.at("wall-ratio");
  const double cells = a.numbers.at("cells");
  // L_z up to 1e6 sigma and 1e5 cells: far beyond any simulated box, and a CVODE system that
  // still solves in seconds.
  check_option(length, "--length", 0.0, 1e6, true);
  if (!(cells >= 4 && cells <= 100000) || cells != std::floor(cells))
    throw std::invalid_argument("--cells " + number_text(cells) + " outside [4, 100000]");
  const bool tc_given = a.numbers.count("Tc") > 0;
  if (tc_given) check_option(a.numbers.at("Tc"), "--Tc", 0.0, kMaxReducedTemperature, true);
  check_option(wall_ratio, "--wall-ratio", 0.0, 1e3, true);
  p.z_min = -0.5 * length;
  p.z_max = 0.5 * length;
  p.cells = static_cast<int>(cells);
  const std::string& boundary = a.choices.at("boundary");
  const std::string& initial = a.choices.at("initial");
  if (boundary == "walls") {
    p.boundary = th::DriftDiffusionBoundary::no_flux_walls;
  } else if (boundary == "periodic") {
    p.boundary = th::DriftDiffusionBoundary::periodic;
  } else {
    throw std::invalid_argument("--boundary '" + boundary + "': use walls or periodic");
  }
  if (initial == "step") {
    p.initial_density = [](double z) { return z > 0.0 ? 1.0 : 0.0; };
  } else if (initial == "uniform") {
    p.initial_density = [](double) { return 1.0; };
  } else {
    throw std::invalid_argument("--initial '" + initial + "': use step or uniform");
  }
  p.output_times = a.lists.at("times");
  for (double time : p.output_times) check_option(time, "--times", 0.0, kMaxReducedTime);
  QuantityTable t;
  t.set("boundary", boundary);
  t.set_count("cells", static_cast<long>(cells));
  t.set("length", length);
  t.set("initial", initial);
  std::shared_ptr<ProfileTable> table;
  const auto profiles = a.choices.find("profiles");
  if (profiles != a.choices.end()) {
    table = std::make_shared<ProfileTable>(ProfileTable::read(profiles->second));
    p.profiles.temperature = table->column(0);
    p.profiles.diffusion = table->column(1);
    p.profiles.mobility = table->column(2);
    p.profiles.potential = table->column(3);
    if (table->columns.size() == 5) p.profiles.thermal_diffusion = table->column(4);
    t.set("profiles", profiles->second);
  } else {
    const auto closure = closure_of(a);
    const double phi = a.numbers.at("phi"), e = a.numbers.at("e");
    check_restitution(e, !tc_given);
    const double chi = checked_chi(closure, phi);
    const double tc = tc_given ? a.numbers.at("Tc") : th::lsjc_temperature(phi, e, chi);
    if (!(tc > 0.0) || !(wall_ratio > 0.0)) throw std::invalid_argument("--Tc and --wall-ratio must be positive");
    const double ratio = wall_ratio, half = 0.5 * length;
    const auto temperature = [tc, ratio, half](double z) { return tc * (1.0 + (ratio - 1.0) * (z / half) * (z / half)); };
    const auto coefficient = [=](auto member) {
      return [=](double z) { return th::binary_mixture_coefficients(phi, e, chi, temperature(z)).*member; };
    };
    p.profiles.temperature = temperature;
    p.profiles.diffusion = coefficient(&th::BinaryMixtureCoefficients::self_diffusion);
    p.profiles.thermal_diffusion = coefficient(&th::BinaryMixtureCoefficients::thermal_diffusion);
    p.profiles.mobility = coefficient(&th::BinaryMixtureCoefficients::mobility);
    p.profiles.potential = coefficient(&th::BinaryMixtureCoefficients::potential);
    t.set("phi", phi);
    t.set("e", e);
    t.set("g0", th::g0_model_name(closure.model));
    t.set("Tc*", tc);
    t.set("wall_ratio", ratio);
  }
  const auto sol = th::solve_drift_diffusion(p);
  t.quantity = "drift-diffusion";
  t.equation = "d rho/dt* = d/dz*[D* d rho/dz* + rho D_T* d ln T*/dz* + B* d(rho U*)/dz*]";
  t.source = "Zamankhan et al. 2002 Eq. 25; method of lines + SUNDIALS CVODE (BDF)";
  t.set_count("cvode_steps", static_cast<long>(sol.steps));
  t.inputs = {"z*"};
  t.columns = {"z*"};
  for (double time : sol.times) t.columns.push_back("rho(t*=" + number_text(time) + ")");
  for (std::size_t i = 0; i < sol.z.size(); ++i) {
    std::vector<double> row = {sol.z[i]};
    for (const auto& d : sol.density) row.push_back(d[i]);
    t.rows.push_back(std::move(row));
  }
  t.notes.push_back("amount sum(rho) h at the output times: " + number_text(sol.amount.front()) + " ... " +
                    number_text(sol.amount.back()) + "; CVODE steps " + std::to_string(sol.steps));
  return t;
}

QuantityTable contact(const QuantityArgs& a) {
  const double sigma = a.numbers.at("sigma"), density = a.numbers.at("density"), stiffness = a.numbers.at("K"),
               k_n = a.numbers.at("kn"), gamma_n = a.numbers.at("gamma-n"), v0 = a.numbers.at("V0");
  const bool wall = a.flags.at("wall"), curve = a.flags.at("curve");
  const std::string& law_name = a.choices.at("law");
  const std::string& end = a.choices.at("end");
  check_option(sigma, "--sigma", kMinDiameter, kMaxDiameter);
  check_option(density, "--density", kMinDensity, kMaxDensity);
  const bool mass_given = a.numbers.count("mass") > 0;
  if (mass_given) check_option(a.numbers.at("mass"), "--mass", 0.0, 1e15, true);
  check_option(stiffness, "--K", 0.0, kMaxStiffness, true);
  check_option(k_n, "--kn", 0.0, kMaxStiffness, true);
  check_option(gamma_n, "--gamma-n", 0.0, 1e12);
  check_option(v0, "--V0", kMinSpeed, kMaxSpeed);
  const double m = mass_given ? a.numbers.at("mass") : th::sphere_mass(density, sigma);
  const double mu = wall ? m : 0.5 * m;
  th::ContactOptions options;
  if (end == "overlap") {
    options.end = th::EndOfContact::overlap_zero;
  } else if (end == "force") {
    options.end = th::EndOfContact::force_zero;
  } else {
    throw std::invalid_argument("--end '" + end + "': use overlap or force");
  }
  options.record_curve = curve;
  th::NormalForceLaw law;
  QuantityTable t;
  t.quantity = "contact";
  t.set("law", law_name);
  t.set("mass", m);
  t.set("reduced_mass", mu);
  t.set("end", end);
  if (law_name == "hertz") {
    law = th::hertz_law(stiffness);
    t.equation = "F = K delta^(3/2); T_c = 3.2181 (mu/K)^(2/5) V^(-1/5)";
    t.source = "Hertz; SPEC.md 2";
    t.set("K", stiffness);
  } else if (law_name == "damped-hertz") {
    th::HertzDampingCoefficient g;
    g.reference_speed = v0;
    law = th::damped_hertz_law(stiffness, g);
    t.equation = "F = K delta^(3/2) + G_n(V) d(delta)/dt, G_n = 1.36 (V/V0)^0.6 + 0.063 (V/V0)^2.8";
    t.source = "Zamankhan et al. 2002 Sec. II B";
    t.set("K", stiffness);
    t.set("V0", v0);
  } else if (law_name == "kelvin") {
    law = th::linear_kelvin_law(k_n, 0.5 * m * gamma_n);
    t.equation = "F = k_n delta + (1/2) m gamma_n d(delta)/dt; t_c = pi (2k_n/m - gamma_n^2/4)^(-1/2)";
    t.source = "Zamankhan et al. 2002 Eq. 12 (Haff & Werner)";
    t.set("k_n", k_n);
    t.set("gamma_n", gamma_n);
  } else {
    throw std::invalid_argument("--law '" + law_name + "': use hertz, damped-hertz or kelvin");
  }
  t.inputs = {"V"};
  t.columns = {"V", "t_c_ode", "e_ode", "F_peak_ode", "delta_max_ode", "t_c_closed", "e_closed", "F_peak_closed"};
  th::ContactResult last;
  for (const auto& point : a.points) {
    const double v = point[0];
    check_option(v, "--V", kMinSpeed, kMaxSpeed);
    // Closed forms first: an over-damped Kelvin contact is reported before any integration.
    double tc = kNotGiven, e = kNotGiven, f = kNotGiven;
    if (law_name == "hertz") {
      const auto h = th::hertz_impact(mu, stiffness, v);
      tc = h.contact_time;
      e = 1.0;
      f = h.peak_force;
    } else if (law_name == "kelvin" && options.end == th::EndOfContact::overlap_zero) {
      const auto k = wall ? th::kelvin_closed_form(mu, k_n, 0.5 * m * gamma_n) : th::linear_spring_dashpot(k_n, gamma_n, m);
      tc = k.contact_time;
      e = k.restitution;
    }
    last = th::integrate_contact(law, mu, v, options);
    t.rows.push_back({v, last.contact_time, last.restitution, last.peak_force, last.max_overlap, tc, e, f});
  }
  t.notes.push_back("closed-form columns are NaN where no closed form exists");
  if (curve) {
    QuantityTable c;
    c.quantity = "contact force-time curve";
    c.equation = t.equation;
    c.source = t.source;
    c.columns = {"t", "delta", "delta_dot", "F"};
    for (const auto& sample : last.curve) c.rows.push_back({sample.time, sample.overlap, sample.overlap_rate, sample.force});
    t.more.push_back(std::move(c));
  }
  return t;
}

QuantityTable cooling(const QuantityArgs& a) {
  const auto closure = closure_of(a);
  const double phi = a.numbers.at("phi"), e = a.numbers.at("e"), theta0 = a.numbers.at("T0"),
               sigma = a.numbers.at("sigma");
  const bool sonine = !a.flags.at("no-sonine");
  check_restitution(e, false);
  const double chi = checked_chi(closure, phi);
  check_option(theta0, "--T0", 0.0, 1e8, true);  // thermal speeds up to 1e4 m/s
  check_option(sigma, "--sigma", kMinDiameter, kMaxDiameter);
  QuantityTable t;
  t.quantity = "cooling";
  t.equation = "theta(t) = theta0/(1 + t/t0)^2, t0 = 2/zeta(theta0)";
  t.source = "Haff 1983; Enskog cooling rate (Garzo & Dufty 1999), THEORY.md 1.7";
  t.set("phi", phi);
  t.set("e", e);
  t.set("g0", chi);
  t.set("theta0", theta0);
  t.set("sigma", sigma);
  t.set("sonine_a2", sonine ? th::hcs_sonine_a2(e) : 0.0);
  t.inputs = {"t"};
  t.columns = {"t", "theta", "theta/theta0", "zeta", "collisions_per_particle", "t0"};
  for (const auto& point : a.points) {
    const double time = point[0];
    check_option(time, "--t", 0.0, 1e12);  // seconds: beyond 1e4 years of cooling
    const auto h = th::haff_cooling(phi, e, chi, theta0, sigma, time, sonine);
    t.rows.push_back({time, h.temperature, h.temperature / theta0, h.cooling_rate, h.collisions_per_particle, h.haff_time});
  }
  return t;
}

QuantityOption number(std::string name, std::string help, std::string fallback, bool required = false) {
  QuantityOption o{std::move(name), Kind::kNumber, std::move(help), std::move(fallback), {}};
  o.required = required;
  return o;
}
QuantityOption flag(std::string name, std::string help) { return {std::move(name), Kind::kFlag, std::move(help), "", {}}; }
QuantityOption choice(std::string name, std::string help, std::string fallback, std::vector<std::string> choices) {
  return {std::move(name), Kind::kChoice, std::move(help), std::move(fallback), std::move(choices)};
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
  q.push_back({"mixing",
               "Fickian mixing of two coloured halves (the paper's Eqs. 16-18, THEORY.md 1.8): light "
               "fraction Phi*(z*, t*) = 1/2 + sum_{n odd} (2/(n pi)) sin(2 n pi z*) exp(-4 pi^2 n^2 "
               "sigma*^2 D* t*) (periodic, Lees-Edwards, decoded Eq. 18) or sin(n pi z*) "
               "exp(-pi^2 n^2 sigma*^2 D* t*) (no-flux walls), z* = z/L_z. Summed until the stated "
               "truncation bound; prints value, error bound and terms used.",
               {{"z", Kind::kSweep, "z* = z/L_z in [-1/2, 1/2]: value, list or range", "-0.5:0.5:0.1", {}},
                number("t", "dimensionless time t* = gamma_dot t >= 0", "30"),
                number("D", "D* = D_z/(sigma^2 gamma_dot) > 0", "", true),
                number("sigma-star", "sigma* = sigma/L_z in (0, 1)", "", true),
                choice("geometry", "walls | periodic", "walls", {"walls", "periodic"}),
                number("tol", "truncation-error bound", "1e-12")},
               mixing});
  q.push_back({"drift-diffusion",
               "Drift-diffusion equation of the paper (Eq. 25, x-independent): d rho/dt* = d/dz*[D* d "
               "rho/dz* + rho D_T* d lnT*/dz* + B* d(rho U*)/dz*], method of lines + SUNDIALS CVODE, zero-flux "
               "walls or periodic. Profiles from --profiles FILE (columns z* T* D* B* U* [D_T*]) or, by "
               "default, a uniform phi with T*(z) = T_c[1 + (r-1)(2z/L)^2] (hot walls, r = --wall-ratio) "
               "and the mixture coefficients of theory/MIXTURE_NOTE.md at each z.",
               with_closure({{"times", Kind::kList, "output times t*: value, list or range", "0:200:50", {}},
                             {"profiles", Kind::kText, "file with columns z* T* D* B* U* [D_T*]", "", {}},
                             number("phi", "uniform solid fraction (default model)", "0.2"),
                             number("e", "restitution (default model)", "0.93"),
                             number("Tc", "centre temperature T* (default: LSJC value at phi, e)", ""),
                             number("wall-ratio", "T*(wall)/T*(centre) > 0", "2"),
                             number("length", "L_z/sigma (domain [-L/2, L/2])", "30"),
                             number("cells", "finite-volume cells", "200"),
                             choice("boundary", "walls | periodic", "walls", {"walls", "periodic"}),
                             choice("initial", "step (light upper half) | uniform", "step", {"step", "uniform"})}),
               drift_diffusion});
  q.push_back({"contact",
               "Normal impact of two spheres (or a sphere on a wall, --wall): contact time, restitution, "
               "peak force. hertz: F = K delta^(3/2), closed form T_c = 3.2181 (mu/K)^(2/5) V^(-1/5) "
               "(SPEC.md 2); damped-hertz: F = K delta^(3/2) + G_n(V) d(delta)/dt with G_n = 1.36 "
               "(V/V0)^0.6 + 0.063 (V/V0)^2.8 kg/s (the paper, Sec. II B); kelvin: F = k_n delta + (1/2) m "
               "gamma_n d(delta)/dt (the paper's Eq. 12), t_c = pi (2k_n/m - gamma_n^2/4)^(-1/2), "
               "e = exp(-gamma_n t_c/2). All laws are also integrated with ARKODE (Dormand-Prince 5(4)) "
               "with root finding.",
               {choice("law", "hertz | damped-hertz | kelvin", "hertz", {"hertz", "damped-hertz", "kelvin"}),
                {"V", Kind::kSweep, "impact speed (m/s): value, list or range", "1.0", {}},
                number("sigma", "diameter (m)", "0.0048"),
                number("density", "material density (kg/m^3)", "2500"),
                number("mass", "particle mass (kg); default rho pi sigma^3/6", ""),
                number("K", "Hertz stiffness K (Pa m^(1/2))", "2240000000"),
                number("kn", "linear stiffness k_n (kg/s^2)", "60000"),
                number("gamma-n", "linear damping gamma_n (1/s)", "3162"),
                number("V0", "reference speed of G_n (m/s)", "1"),
                choice("end", "overlap (delta = 0) | force (F = 0)", "overlap", {"overlap", "force"}),
                flag("wall", "sphere on an immovable wall: reduced mass m instead of m/2"),
                flag("curve", "print the force-time curve of the last speed")},
               contact});
  q.push_back({"cooling",
               "Homogeneous cooling (THEORY.md 1.7): Haff's law theta(t) = theta0/(1 + t/t0)^2, t0 = "
               "2/zeta(theta0), Enskog cooling rate zeta = (8/sqrt(pi))(1-e^2) phi g0 sqrt(theta)/sigma "
               "(1 + 3a2/16), a2 = 16(1-e)(1-2e^2)/(81-17e+30e^2(1-e)) (Haff 1983; Garzo & Dufty 1999; "
               "van Noije & Ernst 1998). Units: theta in m^2/s^2 (T/m), sigma in m, t in s.",
               with_closure({{"t", Kind::kSweep, "times (s): value, list or range", "0:10:1", {}},
                             number("phi", "solid fraction", "0.2"),
                             number("e", "normal restitution in (0, 1]", "0.9"),
                             number("T0", "initial temperature theta0 = T/m (m^2/s^2)", "1"),
                             number("sigma", "diameter (m)", "1"),
                             flag("no-sonine", "drop the a2 correction (Maxwellian rate)")}),
               cooling});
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

const std::vector<Quantity>& theory_quantities() {
  static const std::vector<Quantity> q = make_quantities();
  return q;
}

const Quantity& theory_quantity(const std::string& name) {
  std::string names;
  for (const Quantity& q : theory_quantities()) {
    if (q.name == name) return q;
    names += (names.empty() ? "" : ", ") + q.name;
  }
  throw std::invalid_argument("no theory quantity '" + name + "': " + names);
}

}  // namespace granular::compare
