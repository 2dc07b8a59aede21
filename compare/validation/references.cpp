#include "compare/validation/references.hpp"

#include <algorithm>
#include <boost/math/quadrature/gauss.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "sim/core/constants.hpp"
#include "sim/core/engine.hpp"
#include "sim/core/walls.hpp"
#include "theory/diffusion.hpp"
#include "theory/gaussian_closure.hpp"
#include "theory/radial_distribution.hpp"
#include "theory/simple_shear.hpp"

namespace granular::compare::validation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double x, int digits = 4) {
  std::ostringstream s;
  s.precision(digits);
  s << x;
  return s.str();
}

theory::RadialDistribution closure(const std::string& name, double packing_limit) {
  theory::RadialDistribution c;
  c.model = theory::parse_g0_model(name);
  if (c.model != theory::G0Model::carnahan_starling) c.packing_limit = packing_limit;
  return c;
}

/// Argument access with a record of what was used (unknown arguments are errors).
class Args {
 public:
  Args(const TheoryReference& r) : ref_(r) {}
  std::string get(const std::string& k, const std::string& fallback) {
    used_.push_back(k);
    auto it = ref_.args.find(k);
    return it == ref_.args.end() ? fallback : it->second;
  }
  double number(const std::string& k, double fallback) {
    const std::string s = get(k, "");
    if (s.empty()) return fallback;
    try {
      std::size_t pos = 0;
      const double v = std::stod(s, &pos);
      if (pos != s.size()) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      throw std::invalid_argument(ref_.function + ": argument " + k + " = \"" + s +
                                  "\" must be a number");
    }
  }
  void finish() const {
    for (const auto& [k, v] : ref_.args)
      if (std::find(used_.begin(), used_.end(), k) == used_.end())
        throw std::invalid_argument(ref_.function + ": unknown argument '" + k + "'");
  }

 private:
  const TheoryReference& ref_;
  std::vector<std::string> used_;
};

Measured need(const MeasuredLookup& lookup, const std::string& name) {
  auto m = lookup ? lookup(name) : std::nullopt;
  if (!m || !std::isfinite(m->value))
    throw std::runtime_error("theory reference needs the measured " + name + ", which is missing");
  return *m;
}

}  // namespace

double effective_restitution(double e0, double v0_star, double t_star) {
  if (!(e0 > 0.0 && e0 <= 1.0) || !(v0_star > 0.0) || !(t_star > 0.0))
    throw std::invalid_argument("effective_restitution: need 0 < e0 <= 1, V0* > 0, T* > 0");
  if (e0 == 1.0) return 1.0;
  const double sd = std::sqrt(2.0 * t_star);  // s.d. of each relative-velocity component
  auto e_of = [&](double u) {
    return std::clamp(1.0 - (1.0 - e0) * std::pow(u / v0_star, 0.2), 0.0, 1.0);
  };
  // u-integrals: 64-point Gauss-Legendre on [0, mu + 12 sd] (the Gaussian is below 1e-31 beyond;
  // the integrand behaves as u^3.2 at 0, smooth enough for ~1e-9 relative accuracy).
  using GaussU = boost::math::quadrature::gauss<double, 64>;
  // Directions: mu_k = -k_x k_z is even under k -> -k, so the half sphere cos(theta) in [0, 1]
  // suffices; 12-point Gauss-Legendre in cos(theta), 24 equispaced azimuths (the integrand is a
  // smooth periodic function of the azimuth).
  using GaussC = boost::math::quadrature::gauss<double, 12>;
  constexpr int kAzimuth = 24;
  const auto& xu = GaussU::abscissa();
  const auto& wu = GaussU::weights();
  const auto& xc = GaussC::abscissa();
  const auto& wc = GaussC::weights();
  double num = 0.0, den = 0.0;
  auto add_direction = [&](double c, double weight) {
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    for (int a = 0; a < kAzimuth; ++a) {
      const double phi = 2.0 * std::numbers::pi * (a + 0.5) / kAzimuth;
      const double mu = -s * std::cos(phi) * c;
      const double hi = std::max(0.0, mu) + 12.0 * sd;
      const double half = 0.5 * hi;
      double n = 0.0, d = 0.0;
      for (std::size_t i = 0; i < xu.size(); ++i) {
        for (double sign : {1.0, -1.0}) {
          if (xu[i] == 0.0 && sign < 0.0) continue;
          const double u = half * (1.0 + sign * xu[i]);
          const double z = (u - mu) / sd;
          const double g = wu[i] * u * u * u * std::exp(-0.5 * z * z);
          const double e = e_of(u);
          d += g;
          n += g * (1.0 - e * e);
        }
      }
      num += weight * n * half;
      den += weight * d * half;
    }
  };
  // cos(theta) in [0, 1]: nodes (1 + x)/2 of the [-1, 1] rule.
  for (std::size_t i = 0; i < xc.size(); ++i) {
    for (double sign : {1.0, -1.0}) {
      if (xc[i] == 0.0 && sign < 0.0) continue;
      add_direction(0.5 * (1.0 + sign * xc[i]), wc[i]);
    }
  }
  const double loss = std::clamp(num / den, 0.0, 1.0);
  return std::sqrt(1.0 - loss);
}

RestitutionLaw restitution_law(const core::Scene& scene) {
  RestitutionLaw law;
  if (const auto* c = std::get_if<core::ConstantRestitution>(&scene.restitution)) {
    law.e0 = c->e;
  } else {
    const auto& iv = std::get<core::ImpactVelocityRestitution>(scene.restitution);
    law.velocity_dependent = true;
    law.e0 = iv.e0;
    const double gamma_dot = scene.shear_rate();
    if (!(gamma_dot > 0.0))
      throw std::invalid_argument("impact-velocity restitution in theory needs a sheared scene");
    law.v0_star = iv.v0 / (scene.particles.diameter * gamma_dot);
  }
  return law;
}

double theory_restitution(const RestitutionLaw& law, double t_star, bool use_e0) {
  if (!law.velocity_dependent || use_e0) return law.e0;
  return effective_restitution(law.e0, law.v0_star, t_star);
}

ShearPrediction predict_shear(const std::string& theory_name, double phi, const RestitutionLaw& law,
                              const std::string& g0_name, double packing_limit, bool use_e0) {
  const theory::RadialDistribution cl = closure(g0_name, packing_limit);
  ShearPrediction p;
  p.g0 = theory::g0(cl, phi);
  auto solve = [&](double e) {
    ShearPrediction q;
    q.e_used = e;
    q.g0 = p.g0;
    if (theory_name == "lsjc" || theory_name == "gd99") {
      const theory::SimpleShearState s = theory_name == "lsjc"
                                             ? theory::lsjc_simple_shear(phi, e, p.g0)
                                             : theory::gd99_simple_shear(phi, e, p.g0);
      q.t_star = q.t_gradient = q.t_vorticity = q.t_flow = s.t_star;
      q.p_xz = -s.shear_stress;
      q.pressure = s.pressure;
    } else if (theory_name == "gaussian_closure") {
      const theory::GaussianClosureResult g = theory::gaussian_closure_simple_shear(phi, e, p.g0);
      q.t_star = g.t_star;
      q.t_flow = g.temperature.xx;
      q.t_gradient = g.temperature.yy;  // theory y = paper z (gradient)
      q.t_vorticity = g.temperature.zz;
      q.p_xz = g.stress.xy;
      q.pressure = g.pressure;
    } else {
      throw std::invalid_argument("unknown theory '" + theory_name + "' (lsjc | gd99 | gaussian_closure)");
    }
    return q;
  };
  if (!law.velocity_dependent || use_e0) return solve(law.e0);
  // Fixed point T = F(e_eff(T)): |d ln F / d ln T| ~ 0.1 (e_eff depends on T^(1/10)), so plain
  // iteration contracts fast.
  ShearPrediction q = solve(law.e0);
  for (int it = 0; it < 100; ++it) {
    const double e = effective_restitution(law.e0, law.v0_star, q.t_star);
    const ShearPrediction next = solve(e);
    const bool done = std::abs(next.t_star - q.t_star) <= 1e-10 * q.t_star;
    q = next;
    if (done) return q;
  }
  throw std::runtime_error("predict_shear: self-consistent e_eff iteration did not converge");
}

const std::vector<std::string>& theory_function_names() {
  static const std::vector<std::string> kNames = {
      "T_star_lsjc",          "T_star_gd99",
      "T_star_gaussian_closure", "P_star_xz_gaussian_closure",
      "pressure_star_gaussian_closure", "D_star_z_seed",
      "D_star_z_grad",        "mean_free_time_enskog",
      "half_vorticity",       "Q6_sqrtNb_uncorrelated",
      "wall_normal_stress_balance"};
  return kNames;
}

TheoryEvaluation evaluate_theory(const TheoryReference& ref, const core::Scene& scene,
                                 const MeasuredLookup& measured) {
  const std::string& f = ref.function;
  Args args(ref);
  TheoryEvaluation out;
  const double phi = scene.particles.solid_fraction;
  if (f == "half_vorticity") {
    args.finish();
    out.value.value = 0.5;
    out.note = "<omega_y> = (1/2) dU_x/dz = gamma_dot/2 (kinematics of rotation with the flow)";
    return out;
  }
  if (f == "wall_normal_stress_balance") {
    // Momentum balance along z between walls, for time averages of a steady state: the top
    // wall carries its load W, the bottom wall W plus the grains' weight N m g; as a stress on
    // the face, P*_zz = F / (Lx Ly) * pi/6 in the run's reduced units.
    const std::string wall = args.get("wall", "bottom");
    args.finish();
    const auto* w = std::get_if<core::Walls>(&scene.boundary);
    if (w == nullptr) throw std::invalid_argument(f + ": the scene has no walls");
    if (wall != "bottom" && wall != "top") throw std::invalid_argument(f + ": wall is bottom or top");
    const core::UnitSystem u = core::reduced_units(scene);
    const core::Vec3 L = scene.box_lengths() / u.length;
    const double n = static_cast<double>(scene.particles.count);
    const double g = -scene.gravity()[2] * u.time * u.time / u.length;  // reduced, along -z
    const double load = core::loaded_wall(scene).load;
    const double force = wall == "top" ? load : load + n * g;
    out.value.value = force / (L[0] * L[1]) * core::kPi / 6.0;
    out.note = wall == "top" ? "P*_zz(top) = W / A (pi/6): the load" : "P*_zz(bottom) = (W + N m g) / A (pi/6)";
    return out;
  }
  if (f == "Q6_sqrtNb_uncorrelated") {
    args.finish();
    // N_b Q6^2 ~ chi^2_13 / 13 for random bonds, so E[Q6 sqrt(N_b)] = E[chi_13]/sqrt(13).
    out.value.value = std::sqrt(2.0 / 13.0) * std::tgamma(7.0) / std::tgamma(6.5);
    out.note = "random bonds: N_b Q6^2 ~ chi^2_13/13 (THEORY.md 1.9)";
    return out;
  }
  const std::string g0_name = args.get("g0", f.rfind("T_star_lsjc", 0) == 0 || f.rfind("D_star_z", 0) == 0
                                                 ? "seed"
                                                 : "carnahan-starling");
  const double packing = args.number("packing_limit", kNaN);
  const std::string rmode = args.get("restitution", "effective");
  if (rmode != "effective" && rmode != "e0")
    throw std::invalid_argument(f + ": restitution must be effective or e0");
  const bool use_e0 = rmode == "e0";
  const RestitutionLaw law = restitution_law(scene);
  std::ostringstream note;
  note << "g0 = " << g0_name;

  if (f == "T_star_lsjc" || f == "T_star_gd99" || f == "T_star_gaussian_closure" ||
      f == "P_star_xz_gaussian_closure" || f == "pressure_star_gaussian_closure") {
    const std::string component = f == "T_star_gaussian_closure" ? args.get("component", "trace") : "trace";
    args.finish();
    const std::string th = f == "T_star_lsjc" ? "lsjc" : f == "T_star_gd99" ? "gd99" : "gaussian_closure";
    const ShearPrediction p = predict_shear(th, phi, law, g0_name, packing, use_e0);
    if (f == "P_star_xz_gaussian_closure") {
      out.value.value = p.p_xz;
    } else if (f == "pressure_star_gaussian_closure") {
      out.value.value = p.pressure;
    } else if (component == "trace") {
      out.value.value = p.t_star;
    } else if (component == "gradient") {
      out.value.value = p.t_gradient;
    } else if (component == "vorticity") {
      out.value.value = p.t_vorticity;
    } else if (component == "flow") {
      out.value.value = p.t_flow;
    } else {
      throw std::invalid_argument(f + ": component must be trace | flow | vorticity | gradient");
    }
    note << " (" << fmt(p.g0) << ")";
    if (law.velocity_dependent && !use_e0)
      note << "; e(Vn) law e0 = " << law.e0 << ", V0* = " << fmt(law.v0_star)
           << ": self-consistent e_eff = " << fmt(p.e_used, 5) << " at T* = " << fmt(p.t_star);
    else
      note << "; e = " << p.e_used;
    out.note = note.str();
    return out;
  }

  if (f == "D_star_z_seed" || f == "D_star_z_grad" || f == "mean_free_time_enskog") {
    const std::string temp = args.get("temperature", "measured");
    args.finish();
    double t = 0.0, tz = 0.0, t_rel_err = 0.0, tz_rel_err = 0.0;
    if (temp == "measured") {
      const Measured mt = need(measured, "T_star");
      const Measured mz = need(measured, "T_star_zz");
      t = mt.value;
      tz = mz.value;
      t_rel_err = std::isfinite(mt.error) ? mt.error / t : 0.0;
      tz_rel_err = std::isfinite(mz.error) ? mz.error / tz : 0.0;
    } else if (temp == "gaussian_closure") {
      const ShearPrediction p = predict_shear("gaussian_closure", phi, law, g0_name, packing, use_e0);
      t = p.t_star;
      tz = p.t_gradient;
    } else {
      throw std::invalid_argument(f + ": temperature must be measured | gaussian_closure");
    }
    const double e = theory_restitution(law, t, use_e0);
    const double chi = theory::g0(closure(g0_name, packing), phi);
    if (f == "D_star_z_seed") {
      out.value.value = theory::self_diffusion_lateral_seed(phi, e, chi, tz);
      out.value.error = 0.5 * tz_rel_err * out.value.value;
    } else if (f == "D_star_z_grad") {
      out.value.value = theory::self_diffusion_gradient_grad(phi, e, chi, t, tz);
      out.value.error = std::hypot(tz_rel_err, 0.5 * t_rel_err) * out.value.value;
    } else {
      const double omega = 24.0 / std::sqrt(std::numbers::pi) * phi * chi * std::sqrt(t);
      out.value.value = 1.0 / omega;
      out.value.error = 0.5 * t_rel_err * out.value.value;
    }
    note << " (" << fmt(chi) << "); e = " << fmt(e, 5) << "; T* = " << fmt(t) << ", T_z* = " << fmt(tz)
         << " (" << temp << ")";
    out.note = note.str();
    return out;
  }
  throw std::invalid_argument("unknown theory function '" + f + "'");
}

}  // namespace granular::compare::validation
