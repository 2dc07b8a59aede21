#include "sim/dem/binary_collision.hpp"

#include <array>
#include <boost/math/tools/roots.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/core/scene.hpp"
#include "sim/dem/dopri5.hpp"
#include "sim/dem/model_params.hpp"

namespace granular::dem {
namespace {

using core::Vec3;
using contact::SpringMode;

// State layout (reduced units): x0 x1 v0 v1 w0 w1 xi, 3 doubles each.
constexpr int kX0 = 0, kX1 = 3, kV0 = 6, kV1 = 9, kW0 = 12, kW1 = 15, kXi = 18, kLen = 21;

Vec3 get(const double* y, int at) { return {y[at], y[at + 1], y[at + 2]}; }
void put(double* y, int at, const Vec3& v) {
  y[at] = v[0];
  y[at + 1] = v[1];
  y[at + 2] = v[2];
}

struct Geometry {
  Vec3 k = Vec3::Zero();
  Vec3 v = Vec3::Zero();  // contact-point velocity of 0 relative to 1
  double delta = 0.0;
  double delta_dot = 0.0;
};

struct Eval {
  Geometry geo;
  bool touching = false;
  double g = 0.0;
  double fn = 0.0;
  Vec3 f0 = Vec3::Zero(), f1 = Vec3::Zero(), torque = Vec3::Zero(), xi = Vec3::Zero();
};

/// Hermite cubic through (0, p0, m0) and (h, p1, m1), evaluated at t in [0, h].
double hermite(double t, double h, double p0, double m0, double p1, double m1) {
  const double s = t / h, s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * m0 + (-2 * s3 + 3 * s2) * p1 +
         (s3 - s2) * h * m1;
}

template <class Model>
class TwoBody {
 public:
  TwoBody(const Model& model, bool wall, double inertia, std::function<double(double)> impact_g)
      : model_(model), wall_(wall), inv_inertia_(1.0 / inertia), impact_g_(std::move(impact_g)) {}

  [[nodiscard]] Geometry geometry(const double* y) const {
    Geometry g;
    const Vec3 x0 = get(y, kX0), v0 = get(y, kV0), w0 = get(y, kW0);
    if (wall_) {
      g.k = Vec3(0.0, 0.0, -1.0);
      g.delta = 0.5 - x0[2];
      g.v = contact::contact_velocity(g.k, v0, w0, 0.5);
    } else {
      const Vec3 d = get(y, kX1) - x0;
      const double r = d.norm();
      g.k = d / r;
      g.delta = 1.0 - r;
      g.v = contact::contact_velocity(g.k, v0 - get(y, kV1), w0 + get(y, kW1), 0.5);
    }
    g.delta_dot = g.k.dot(g.v);
    return g;
  }

  template <SpringMode M>
  [[nodiscard]] Eval evaluate(const double* y, double dt) const {
    Eval e;
    e.geo = geometry(y);
    // A contact that starts at t = 0 with zero overlap is "in contact" from t = 0 on, so the
    // dashpot force is on from the first stage (no jump inside the first step).
    e.touching = e.geo.delta > 0.0 || (e.geo.delta == 0.0 && active_);
    if (!e.touching) return e;
    e.g = active_ ? g_ : impact_g_(e.geo.delta_dot);
    const auto pf =
        model_.template evaluate<M>(e.geo.k, e.geo.delta, e.geo.v, e.g, get(y, kXi), dt);
    e.fn = pf.fn;
    e.f0 = -pf.fn * e.geo.k + pf.ft;
    e.f1 = -e.f0;
    e.torque = 0.5 * e.geo.k.cross(pf.ft);
    e.xi = pf.xi;
    return e;
  }

  void rhs(const double* y, double* ydot) {
    ++evaluations_;
    const Eval e = evaluate<SpringMode::kRate>(y, 0.0);
    put(ydot, kX0, get(y, kV0));
    put(ydot, kV0, e.f0);
    put(ydot, kW0, e.torque * inv_inertia_);
    if (wall_) {
      put(ydot, kX1, Vec3::Zero());
      put(ydot, kV1, Vec3::Zero());
      put(ydot, kW1, Vec3::Zero());
    } else {
      put(ydot, kX1, get(y, kV1));
      put(ydot, kV1, e.f1);
      put(ydot, kW1, e.torque * inv_inertia_);
    }
    put(ydot, kXi, (e.touching && Model::kHasSpring) ? e.xi : Vec3::Zero());
  }

  /// Starts the contact history (and the Verlet forces) for the initial state.
  void prime(const double* y) {
    const Geometry geo = geometry(y);
    if (geo.delta >= 0.0 && geo.delta_dot > 0.0) {
      active_ = true;
      g_ = impact_g_(geo.delta_dot);
    }
    last_ = evaluate<SpringMode::kRate>(y, 0.0);
  }

  /// Velocity Verlet step with rotation; the spring history advances inside the force call.
  void verlet_step(double* y, double dt) {
    kick(y, 0.5 * dt);
    for (int d = 0; d < 3; ++d) {
      y[kX0 + d] += dt * y[kV0 + d];
      y[kX1 + d] += dt * y[kV1 + d];
    }
    ++evaluations_;
    last_ = evaluate<SpringMode::kStep>(y, dt);
    if (last_.touching) {
      if (!active_) {
        active_ = true;
        g_ = last_.g;
      }
      if constexpr (Model::kHasSpring) put(y, kXi, last_.xi);
    } else {
      active_ = false;
      put(y, kXi, Vec3::Zero());
    }
    kick(y, 0.5 * dt);
  }

  /// After an accepted Dormand-Prince step: record new contacts, clear ended ones, project the
  /// spring onto the Coulomb cone. Returns true when y or the right-hand side changed.
  bool update_history(double* y) {
    const Geometry geo = geometry(y);
    bool changed = false;
    if (geo.delta > 0.0) {
      if (!active_) {
        active_ = true;
        g_ = impact_g_(geo.delta_dot);
        changed = true;
      }
      if constexpr (Model::kHasSpring) {
        const auto e = evaluate<SpringMode::kStep>(y, 0.0);
        if (e.xi != get(y, kXi)) {
          put(y, kXi, e.xi);
          changed = true;
        }
      }
    } else if (active_) {
      active_ = false;
      put(y, kXi, Vec3::Zero());
      changed = true;
    }
    return changed;
  }

  [[nodiscard]] std::int64_t evaluations() const { return evaluations_; }
  [[nodiscard]] double damping() const { return g_; }
  [[nodiscard]] bool wall() const { return wall_; }
  [[nodiscard]] double inertia() const { return 1.0 / inv_inertia_; }

 private:
  void kick(double* y, double h) {
    for (int d = 0; d < 3; ++d) {
      y[kV0 + d] += h * last_.f0[d];
      y[kW0 + d] += h * last_.torque[d] * inv_inertia_;
      if (!wall_) {
        y[kV1 + d] += h * last_.f1[d];
        y[kW1 + d] += h * last_.torque[d] * inv_inertia_;
      }
    }
  }

  Model model_;
  bool wall_;
  double inv_inertia_;
  std::function<double(double)> impact_g_;
  bool active_ = false;
  double g_ = 0.0;
  Eval last_;
  std::int64_t evaluations_ = 0;
};

double elastic_energy(const ReducedLaws& laws, double delta) {
  if (delta <= 0.0) return 0.0;
  if (laws.normal_kind == NormalKind::kLinear) return 0.5 * laws.linear.kn * delta * delta;
  return 0.4 * laws.hertz.kn * delta * delta * std::sqrt(delta);  // both Hertz laws
}

template <class Model>
BinaryCollisionResult run(const BinaryCollisionSetup& s, const ReducedLaws& laws,
                          const Model& model, double t_unit, double mass) {
  const double inertia = s.kappa / 4.0;
  const double force_unit = mass * s.diameter / (t_unit * t_unit);
  const double length_unit = s.diameter, speed_unit = s.diameter / t_unit;
  // Impact damping in reduced units: the law of the normal model, or the caller's G_n(V).
  std::function<double(double)> impact_g;
  if (s.damping && laws.normal_kind == NormalKind::kHertz) {
    impact_g = [&s, t_unit, mass, speed_unit](double vn) {
      return s.damping(std::abs(vn) * speed_unit) * t_unit / mass;
    };
  } else {
    impact_g = [&model](double vn) { return model.normal.impact_damping(vn); };
  }
  TwoBody<Model> body(model, s.wall, inertia, impact_g);

  std::array<double, kLen> y{};
  const double vt = s.tangential_speed / speed_unit;
  const double d0 = s.initial_overlap / length_unit;
  if (s.wall) {
    put(y.data(), kX0, Vec3(0.0, 0.0, 0.5 - d0));
    put(y.data(), kV0, Vec3(vt, 0.0, -1.0));
  } else {
    put(y.data(), kX0, Vec3(0.0, 0.0, -0.5 * (1.0 - d0)));
    put(y.data(), kX1, Vec3(0.0, 0.0, 0.5 * (1.0 - d0)));
    put(y.data(), kV0, Vec3(0.5 * vt, 0.0, 0.5));
    put(y.data(), kV1, Vec3(-0.5 * vt, 0.0, -0.5));
  }
  put(y.data(), kW0, Vec3(0.0, s.spin * t_unit, 0.0));
  body.prime(y.data());

  const double reduced_mass = s.wall ? 1.0 : 0.5;
  const double tc_pred = contact_time_estimate(laws, 1.0, reduced_mass);
  const double dt = s.params.dt > 0.0 ? s.params.dt / t_unit : tc_pred / s.params.dt_fraction_of_tc;
  const bool adaptive = laws.integrator == IntegratorKind::kDopri5 && s.params.rtol > 0.0;
  const double t_end = s.stop_time > 0.0 ? s.stop_time / t_unit : 50.0 * tc_pred;

  auto energy = [&](const double* q) {
    const Geometry g = body.geometry(q);
    double e = 0.5 * get(q, kV0).squaredNorm() + 0.5 * inertia * get(q, kW0).squaredNorm();
    if (!s.wall) e += 0.5 * get(q, kV1).squaredNorm() + 0.5 * inertia * get(q, kW1).squaredNorm();
    return e + elastic_energy(laws, g.delta);
  };

  BinaryCollisionResult out;
  out.dt = dt * t_unit;
  out.mass = mass;
  out.reduced_mass = reduced_mass * mass;
  out.energy_initial = energy(y.data()) * force_unit * length_unit;
  const Geometry g0 = body.geometry(y.data());
  const Vec3 vt0 = g0.v - g0.delta_dot * g0.k;

  std::unique_ptr<Dopri5> dp;
  if (laws.integrator == IntegratorKind::kDopri5) {
    const double atol = s.params.atol > 0.0 ? s.params.atol : s.params.rtol * 1e-3;
    dp = std::make_unique<Dopri5>(
        kLen, y.data(), 0.0, [&body](double, const double* q, double* qd) { body.rhs(q, qd); },
        adaptive ? 0.0 : dt, s.params.rtol, atol, dt);
  }

  auto record = [&](double t, const double* q) {
    const Eval e = body.template evaluate<SpringMode::kRate>(q, 0.0);
    CurveSample c;
    c.t = t * t_unit;
    c.delta = e.geo.delta * length_unit;
    c.delta_dot = e.geo.delta_dot * speed_unit;
    c.fn = e.touching ? e.fn * force_unit : 0.0;
    c.force = e.f0 * force_unit;
    c.normal_force = e.touching ? Vec3(-e.fn * force_unit * e.geo.k) : Vec3::Zero();
    return c;
  };

  const auto start = std::chrono::steady_clock::now();
  double t = 0.0;
  Geometry prev = g0;
  double t_prev = 0.0;
  bool started = g0.delta > 0.0;
  double fn_m1 = 0.0, t_m1 = 0.0;  // the previous sample
  double peak = -std::numeric_limits<double>::infinity(), t_peak = 0.0;
  double peak_before = 0.0, peak_after = 0.0, tb = 0.0, ta = 0.0;
  bool need_after = false;
  if (s.record_curve) out.curve.push_back(record(0.0, y.data()));
  while (t < t_end * (1.0 - 1e-12)) {
    if (dp) {
      t = dp->step(t_end);
      if (body.update_history(y.data())) dp->reset(t);
    } else {
      const double h = std::min(dt, t_end - t);
      body.verlet_step(y.data(), h);
      t += h;
    }
    ++out.steps;
    const Geometry geo = body.geometry(y.data());
    const CurveSample c = record(t, y.data());
    if (s.record_curve) out.curve.push_back(c);
    const double fn = c.fn / force_unit;
    if (need_after) {
      peak_after = fn;
      ta = t;
      need_after = false;
    }
    if (geo.delta > 0.0) {
      started = true;
      out.max_overlap = std::max(out.max_overlap, geo.delta * length_unit);
      if (fn > peak) {
        peak = fn;
        t_peak = t;
        peak_before = fn_m1;
        tb = t_m1;
        need_after = true;
      }
    }
    fn_m1 = fn;
    t_m1 = t;
    if (started && geo.delta <= 0.0 && s.stop_time <= 0.0) {
      // End of contact: root of the Hermite interpolant of delta on [t_prev, t].
      const double h = t - t_prev;
      // delta(t) has slope d delta/dt = k.V = delta_dot at both ends.
      auto fpos = [&](double tau) {
        return hermite(tau, h, prev.delta, prev.delta_dot, geo.delta, geo.delta_dot);
      };
      double root = h;
      if (fpos(0.0) > 0.0 && fpos(h) <= 0.0) {
        std::uintmax_t iters = 100;
        const auto r = boost::math::tools::toms748_solve(
            fpos, 0.0, h, fpos(0.0), fpos(h), boost::math::tools::eps_tolerance<double>(50),
            iters);
        root = 0.5 * (r.first + r.second);
      }
      out.contact_time = (t_prev + root) * t_unit;
      out.separated = true;
      break;
    }
    prev = geo;
    t_prev = t;
  }
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!out.separated && s.stop_time <= 0.0) out.contact_time = std::numeric_limits<double>::quiet_NaN();

  // Peak force refined by the parabola through the samples around the largest one.
  if (std::isfinite(peak)) {
    double fpk = peak;
    if (tb < t_peak && ta > t_peak) {
      const double x0 = tb - t_peak, x2 = ta - t_peak;
      const double d0 = peak_before - peak, d2 = peak_after - peak;
      // f(x) = peak + b x + a x^2 through (x0, d0) and (x2, d2)
      const double a = (d0 / x0 - d2 / x2) / (x0 - x2);
      const double b = d0 / x0 - a * x0;
      if (a < 0.0) fpk = peak - b * b / (4.0 * a);
    }
    out.peak_force = fpk * force_unit;
  }
  const Geometry g1 = body.geometry(y.data());
  out.restitution = -g1.delta_dot / g0.delta_dot;
  const Vec3 vt1 = g1.v - g1.delta_dot * g1.k;
  const double vt0sq = vt0.squaredNorm();
  out.tangential_restitution = vt0sq > 0.0 ? -vt1.dot(vt0) / vt0sq : 0.0;
  out.energy_final = energy(y.data()) * force_unit * length_unit;
  out.impact_damping = body.damping() * mass / t_unit;
  out.force_evaluations = body.evaluations();
  out.final_velocity = get(y.data(), kV0) * speed_unit;
  out.final_spin = get(y.data(), kW0) / t_unit;
  return out;
}

template <class Normal>
BinaryCollisionResult dispatch_tangential(const BinaryCollisionSetup& s, const ReducedLaws& laws,
                                          const Normal& normal, double t_unit, double mass) {
  using namespace contact;
  switch (laws.tangential_kind) {
    case TangentialKind::kNone:
      return run(s, laws, ContactModel<Normal, NoTangential>{normal, {}}, t_unit, mass);
    case TangentialKind::kViscousCoulomb:
      return run(s, laws, ContactModel<Normal, ViscousCoulomb>{normal, laws.viscous}, t_unit, mass);
    case TangentialKind::kEq20:
      return run(s, laws, ContactModel<Normal, ImpactViscousCoulomb>{normal, laws.eq20}, t_unit,
                 mass);
    case TangentialKind::kMindlin:
      return run(s, laws, ContactModel<Normal, MindlinSpring>{normal, laws.mindlin}, t_unit, mass);
  }
  throw core::SceneError("dem.tangential_model", "?", "unknown");
}

/// A collision the integration did not resolve: the result is impossible for the contact law
/// (energy gained although it dissipates, e > 1) or the contact never ended with only a few
/// steps inside it. Both mean the time step is too large for the contact time.
void check_resolved(const BinaryCollisionSetup& s, const BinaryCollisionResult& r, double tc) {
  const std::string step = "dt = " + core::format_value(r.dt) + " s against a contact time t_c ~ " +
                           core::format_value(tc) + " s";
  const bool dissipative = r.impact_damping > 0.0 ||
                           (s.params.tangential_model != "none" &&
                            (s.tangential_speed != 0.0 || s.spin != 0.0));
  // Verlet and Dormand-Prince at dt <= t_c/10 keep the energy of an elastic contact within
  // ~1e-3; a dissipative one can only lose energy (1e-6 allows for rounding).
  const double tolerance = dissipative ? 1e-6 : 1e-2;
  // e > 1 is checked only head-on: in an oblique contact the normal turns, and e alone is no
  // energy balance.
  const bool head_on = s.tangential_speed == 0.0 && s.spin == 0.0;
  const bool gained = r.energy_final > r.energy_initial * (1.0 + tolerance) ||
                      (dissipative && head_on && r.restitution > 1.0 + tolerance);
  if (gained)
    throw core::SimulationError(
        "binary collision not resolved: e = " + core::format_value(r.restitution) +
        ", energy " + core::format_value(r.energy_final / r.energy_initial) + " x initial" +
        (dissipative ? " although the contact law dissipates" : " for an elastic contact law") +
        "; the time step is too large (" + step + "); use a smaller dt or a larger dt fraction");
  if (s.stop_time <= 0.0 && !r.separated && r.steps < 20)
    throw core::SimulationError(
        "binary collision not resolved: no separation within 50 t_c in " +
        std::to_string(r.steps) + " steps; the time step is too large (" + step +
        "); use a smaller dt or a larger dt fraction");
}

}  // namespace

BinaryCollisionResult simulate_binary_collision(const BinaryCollisionSetup& s) {
  // Finite, physically sensible inputs (the ranges of sim/core/scene.hpp, core::limits).
  auto in_range = [](double v, double lo, double hi, const char* key, const char* unit) {
    if (!(v >= lo && v <= hi))
      throw core::SceneError(key, core::format_value(v) + " " + unit,
                             "allowed range [" + core::format_value(lo) + " " + unit + ", " +
                                 core::format_value(hi) + " " + unit + "]");
  };
  namespace L = core::limits;
  in_range(s.diameter, L::kMinDiameter, L::kMaxDiameter, "diameter", "m");
  in_range(s.density, L::kMinDensity, L::kMaxDensity, "density", "kg/m^3");
  in_range(s.normal_speed, L::kMinSpeed, L::kMaxSpeed, "normal_speed", "m/s");
  in_range(s.tangential_speed, -L::kMaxSpeed, L::kMaxSpeed, "tangential_speed", "m/s");
  // Surface speed sigma |omega| / 2 bounded like the other speeds.
  const double max_spin = 2.0 * L::kMaxSpeed / s.diameter;
  in_range(s.spin, -max_spin, max_spin, "spin", "1/s");
  if (!(s.kappa > 0.0 && s.kappa <= 2.0 / 3.0))
    throw core::SceneError("kappa", core::format_value(s.kappa), "allowed range (0, 2/3]");
  if (!(s.initial_overlap >= 0.0 && s.initial_overlap < 0.5 * s.diameter))
    throw core::SceneError("initial_overlap", core::format_value(s.initial_overlap),
                           "allowed range [0, sigma/2)");
  in_range(s.wall_stiffness_factor, 1e-3, 1e3, "wall_stiffness_factor", "");
  const double mass = s.density * core::kPi * s.diameter * s.diameter * s.diameter / 6.0;
  const double t_unit = s.diameter / s.normal_speed;
  core::UnitSystem u;
  u.length = s.diameter;
  u.mass = mass;
  u.time = t_unit;
  ReducedLaws laws = reduce(s.params, u);
  if (s.wall) {
    laws.linear.kn *= s.wall_stiffness_factor;
    laws.hertz.kn *= s.wall_stiffness_factor;
    laws.hertz_restitution.kn *= s.wall_stiffness_factor;
    laws.hertz_restitution.reduced_mass = 1.0;  // against an immovable wall
  }
  const double tc = contact_time_estimate(laws, 1.0, s.wall ? 1.0 : 0.5) * t_unit;
  // stop_time bounds the run like the 50 t_c of an unbounded one, with room for long studies.
  in_range(s.stop_time, 0.0, 1e4 * tc, "stop_time", "s");
  const BinaryCollisionResult r =
      laws.normal_kind == NormalKind::kLinear ? dispatch_tangential(s, laws, laws.linear, t_unit, mass)
      : laws.normal_kind == NormalKind::kHertz
          ? dispatch_tangential(s, laws, laws.hertz, t_unit, mass)
          : dispatch_tangential(s, laws, laws.hertz_restitution, t_unit, mass);
  check_resolved(s, r, tc);
  return r;
}

}  // namespace granular::dem
