#include "sim/dem/model_params.hpp"

#include <cmath>
#include <sstream>

#include "sim/core/error.hpp"

namespace granular::dem {
namespace {

void require(bool ok, const std::string& key, double v, const std::string& allowed) {
  core::require_scene(ok, "dem." + key, v, allowed);
}

NormalKind parse_normal(const std::string& s, const std::string& hertz_damping) {
  if (hertz_damping != "impact_velocity" && hertz_damping != "restitution")
    throw core::SceneError("dem.hertz_damping", "\"" + hertz_damping + "\"",
                           "one of \"impact_velocity\", \"restitution\"");
  if (s == "linear") return NormalKind::kLinear;
  if (s == "hertz")
    return hertz_damping == "restitution" ? NormalKind::kHertzRestitution : NormalKind::kHertz;
  throw core::SceneError("dem.normal_model", "\"" + s + "\"", "one of \"linear\", \"hertz\"");
}

TangentialKind parse_tangential(const std::string& s) {
  if (s == "none") return TangentialKind::kNone;
  if (s == "viscous_coulomb") return TangentialKind::kViscousCoulomb;
  if (s == "eq20") return TangentialKind::kEq20;
  if (s == "mindlin") return TangentialKind::kMindlin;
  throw core::SceneError("dem.tangential_model", "\"" + s + "\"",
                         "one of \"none\", \"viscous_coulomb\", \"eq20\", \"mindlin\"");
}

IntegratorKind parse_integrator(const std::string& s) {
  if (s == "verlet") return IntegratorKind::kVerlet;
  if (s == "dopri5") return IntegratorKind::kDopri5;
  throw core::SceneError("dem.integrator", "\"" + s + "\"", "one of \"verlet\", \"dopri5\"");
}

}  // namespace

void validate_params(const core::DemParams& p) {
  (void)parse_normal(p.normal_model, p.hertz_damping);
  (void)parse_tangential(p.tangential_model);
  (void)parse_integrator(p.integrator);
  // Every range below is closed and finite (NaN fails every comparison). The upper bounds of
  // the stiffnesses and damping rates lie orders of magnitude above hardened steel; the time
  // scales they imply are checked against the run's time unit in reduce().
  require(p.kn > 0.0 && p.kn <= 1e15, "kn", p.kn, "allowed range (0, 1e15] kg/s^2");
  require(p.gamma_n >= 0.0 && p.gamma_n <= 1e12, "gamma_n", p.gamma_n,
          "allowed range [0, 1e12] 1/s");
  require(p.gamma_s >= 0.0 && p.gamma_s <= 1e12, "gamma_s", p.gamma_s,
          "allowed range [0, 1e12] 1/s");
  require(p.hertz_kn > 0.0 && p.hertz_kn <= 1e15, "hertz_kn", p.hertz_kn,
          "allowed range (0, 1e15] Pa m^(1/2)");
  // Negative damping would pump energy into every contact.
  require(p.hertz_gn_a1 >= 0.0 && p.hertz_gn_a1 <= 1e12, "hertz_gn_a1", p.hertz_gn_a1,
          "allowed range [0, 1e12] kg/s");
  require(p.hertz_gn_a2 >= 0.0 && p.hertz_gn_a2 <= 1e12, "hertz_gn_a2", p.hertz_gn_a2,
          "allowed range [0, 1e12] kg/s");
  require(p.hertz_gn_p1 >= 0.0 && p.hertz_gn_p1 <= 10.0, "hertz_gn_p1", p.hertz_gn_p1,
          "allowed range [0, 10]");
  require(p.hertz_gn_p2 >= 0.0 && p.hertz_gn_p2 <= 10.0, "hertz_gn_p2", p.hertz_gn_p2,
          "allowed range [0, 10]");
  require(p.hertz_gn_v0 >= 1e-6 && p.hertz_gn_v0 <= 1e4, "hertz_gn_v0", p.hertz_gn_v0,
          "allowed range [1e-06, 10000] m/s");
  require(p.restitution >= 1e-3 && p.restitution <= 1.0, "restitution", p.restitution,
          "allowed range [0.001, 1]");
  require(p.tangential_damping_ratio >= 0.0 && p.tangential_damping_ratio <= 100.0,
          "tangential_damping_ratio", p.tangential_damping_ratio, "allowed range [0, 100]");
  require(p.poisson_ratio >= 0.0 && p.poisson_ratio < 0.5, "poisson_ratio", p.poisson_ratio,
          "allowed range [0, 0.5)");
  require(p.mu >= 0.0 && p.mu <= 10.0, "mu", p.mu, "allowed range [0, 10]");
  require(p.dt >= 0.0 && std::isfinite(p.dt), "dt", p.dt, "must be >= 0 s (0: automatic)");
  // More than 1e5 steps per contact resolves nothing the paper's 100 does not, at 1000 times
  // the cost.
  require(p.dt_fraction_of_tc >= 1.0 && p.dt_fraction_of_tc <= 1e5, "dt_fraction_of_tc",
          p.dt_fraction_of_tc, "allowed range [1, 1e5]");
  // Double precision cannot deliver a relative accuracy much below 1e-13 (the integrator
  // gives up with "too much accuracy requested").
  require(p.rtol == 0.0 || (p.rtol >= 1e-13 && p.rtol < 1.0), "rtol", p.rtol,
          "allowed range [1e-13, 1) (0: fixed step)");
  require(p.atol >= 0.0 && p.atol < 1.0, "atol", p.atol, "allowed range [0, 1) (0: rtol * 1e-3)");
  // Below ~1e-4 sigma the Verlet list is rebuilt at nearly every step and the engine's list
  // bookkeeping fails (the run stalls, and at 1e-6 sigma it crashes); 0.01 keeps a wide margin.
  require(p.skin >= 0.01 && p.skin <= 2.0, "skin", p.skin, "allowed range [0.01, 2] sigma");
  require(p.max_overlap > 0.0 && p.max_overlap < 1.0, "max_overlap", p.max_overlap,
          "allowed range (0, 1) sigma");
  require(p.threads >= 1 && p.threads <= 1024, "threads", p.threads, "allowed range [1, 1024]");
  const auto t = parse_tangential(p.tangential_model);
  require(t == TangentialKind::kNone || p.mu > 0.0, "mu", p.mu,
          "a frictional tangential_model needs mu > 0 (use \"none\" for smooth spheres)");
}

ReducedLaws reduce(const core::DemParams& p, const core::UnitSystem& u) {
  validate_params(p);
  ReducedLaws r;
  r.normal_kind = parse_normal(p.normal_model, p.hertz_damping);
  r.tangential_kind = parse_tangential(p.tangential_model);
  r.integrator = parse_integrator(p.integrator);
  const double t2m = u.time * u.time / u.mass;
  r.linear.kn = p.kn * t2m;
  r.linear.c = 0.5 * p.gamma_n * u.time;
  r.hertz.kn = p.hertz_kn * std::sqrt(u.length) * t2m;
  r.hertz.damping.a1 = p.hertz_gn_a1 * u.time / u.mass;
  r.hertz.damping.a2 = p.hertz_gn_a2 * u.time / u.mass;
  r.hertz.damping.p1 = p.hertz_gn_p1;
  r.hertz.damping.p2 = p.hertz_gn_p2;
  r.hertz.damping.v0 = p.hertz_gn_v0 * u.time / u.length;
  r.hertz_restitution.kn = r.hertz.kn;
  r.hertz_restitution.alpha = contact::hertz_restitution_damping(p.restitution);
  r.hertz_restitution.reduced_mass = 0.5;  // equal spheres of unit mass
  r.viscous.eta = 0.5 * p.gamma_s * u.time;
  r.viscous.mu = p.mu;
  r.eq20.ratio = p.tangential_damping_ratio;
  r.eq20.mu = p.mu;
  r.mindlin.kt_ratio = contact::mindlin_stiffness_ratio(p.poisson_ratio);
  r.mindlin.damping_ratio = p.tangential_damping_ratio;
  r.mindlin.mu = p.mu;
  // The step, in time units, must be resolvable: below kMinStep a unit of strain (or of
  // sigma/sqrt(theta)) costs more than 1e9 steps, and the run would never end.
  constexpr double kMinStep = 1e-9;
  if (p.dt > 0.0) {
    require(p.dt / u.time >= kMinStep, "dt", p.dt,
            "must be >= " + core::format_value(kMinStep * u.time) + " s (1e-9 time units; " +
                "0: automatic)");
  } else {
    const double step = contact_time_estimate(r, 1.0) / p.dt_fraction_of_tc;
    const bool linear = r.normal_kind == NormalKind::kLinear;
    require(step >= kMinStep, linear ? "kn" : "hertz_kn", linear ? p.kn : p.hertz_kn,
            "gives a contact time t_c = " +
                core::format_value(step * p.dt_fraction_of_tc * u.time) +
                " s, so dt = t_c/dt_fraction_of_tc is below 1e-9 time units (" +
                core::format_value(kMinStep * u.time) + " s); use a softer contact");
  }
  return r;
}

double contact_time_estimate(const ReducedLaws& laws, double v, double reduced_mass) {
  if (laws.normal_kind == NormalKind::kLinear) {
    const auto c = contact::linear_kelvin_collision(laws.linear.kn, laws.linear.c, reduced_mass);
    // Overdamped: the relevant time scale is the elastic half period.
    if (!std::isfinite(c.contact_time))
      return core::kPi * std::sqrt(reduced_mass / laws.linear.kn);
    return c.contact_time;
  }
  return contact::hertz_collision(reduced_mass, laws.hertz.kn, v).contact_time;
}

std::string to_string(NormalKind k) {
  switch (k) {
    case NormalKind::kLinear: return "linear";
    case NormalKind::kHertz: return "hertz";
    case NormalKind::kHertzRestitution: return "hertz (constant restitution)";
  }
  return "?";
}
std::string to_string(TangentialKind k) {
  switch (k) {
    case TangentialKind::kNone: return "none";
    case TangentialKind::kViscousCoulomb: return "viscous_coulomb";
    case TangentialKind::kEq20: return "eq20";
    case TangentialKind::kMindlin: return "mindlin";
  }
  return "?";
}
std::string to_string(IntegratorKind k) { return k == IntegratorKind::kVerlet ? "verlet" : "dopri5"; }

}  // namespace granular::dem
