#include "sim/core/scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sim/core/constants.hpp"
#include "sim/core/engine.hpp"
#include "sim/core/error.hpp"
#include "sim/core/lattice.hpp"

namespace granular::core {
namespace {

void require(bool ok, const std::string& key, double value, const std::string& allowed) {
  require_scene(ok, key, value, allowed);
}

/// "[lo, hi] unit" for messages.
std::string range_text(double lo, double hi, const std::string& unit = "", char open = '[') {
  const std::string u = unit.empty() ? "" : " " + unit;
  return std::string(1, open) + format_value(lo) + u + ", " + format_value(hi) + u + "]";
}

/// Throws unless lo <= v <= hi (NaN fails); the message gives the range in `unit`.
void require_range(double v, double lo, double hi, const std::string& key,
                   const std::string& unit = "", const std::string& note = "") {
  if (v >= lo && v <= hi) return;
  throw SceneError(key, format_value(v) + (unit.empty() ? "" : " " + unit),
                   "allowed range " + range_text(lo, hi, unit) + (note.empty() ? "" : " " + note));
}

}  // namespace

void validate_wall_motion(const Walls& w, double sigma) {
  namespace L = limits;
  require_range(w.bottom_velocity, -L::kMaxWallSpeed, L::kMaxWallSpeed, "boundary.bottom_velocity",
                "m/s");
  require_range(w.top_velocity, -L::kMaxWallSpeed, L::kMaxWallSpeed, "boundary.top_velocity",
                "m/s");
  require(w.top_velocity >= w.bottom_velocity, "boundary.top_velocity", w.top_velocity,
          "must be >= boundary.bottom_velocity (" + format_value(w.bottom_velocity) +
              " m/s): the shear rate is counted positive with u_x growing with z");
  if (w.gap > 0.0) require_range(w.gap / sigma, 4.0, 1e5, "boundary.gap", "sigma");
  // Walls that move apart set the time unit (1 / the apparent shear rate): it must be finite.
  // Compared per gap of 1e5 sigma at most, the widest allowed: a bound on the speed difference.
  const double dv = w.top_velocity - w.bottom_velocity;
  require(dv == 0.0 || dv >= L::kMinShearRate * sigma, "boundary.top_velocity", w.top_velocity,
          "differs from boundary.bottom_velocity by less than the slowest shear the reduced units "
          "allow (" + format_value(L::kMinShearRate) + " 1/s over a gap of one diameter); give "
          "equal speeds for walls at rest relative to each other");
}

namespace {

/// The wall geometry of a bounded scene against the engines' limits and the box.
void validate_walls(const Scene& s, const Walls& w) {
  namespace L = limits;
  const double sigma = s.particles.diameter;
  validate_wall_motion(w, sigma);
  if (w.top_loaded()) {
    require(s.engine == EngineKind::kDem, "boundary.top_wall", 0.0,
            "\"load\" (a wall under constant load, spring-driven) needs engine = \"dem\"");
    const double m = s.particles.mass;
    // Bounds in units of the grain: a wall from a tenth of a grain to 1e9 grains; loads and
    // springs of any granular experiment (the paper's W ~ 3 N m g, K ~ 1e3 N/m).
    require_range(w.top_mass / m, 0.1, 1e9, "boundary.top_mass", "grain masses");
    if (w.top_load_weights != 0.0) {
      require_range(w.top_load_weights, 1e-3, 1e6, "boundary.top_load_weights", "N m g");
      require(s.gravity().norm() > 0.0, "boundary.top_load_weights", w.top_load_weights,
              "is a multiple of the grains' weight: it needs gravity (else give top_load)");
    } else {
      require_range(w.top_load, 0.0, 1e9, "boundary.top_load", "N");
    }
    require_range(w.spring_constant, 1e-9, 1e12, "boundary.spring_constant", "N/m");
  }
  // sigma_w <= sigma: the contact distance (sigma + sigma_w)/2 then fits the engine's cells.
  require_range(w.diameter / sigma, 0.1, 1.0, "boundary.wall_diameter", "sigma",
                "(wall particles no larger than the grains)");
  require_range(w.spacing / sigma, 0.5 * w.diameter / sigma, L::kMaxWallSpacing,
                "boundary.wall_spacing", "sigma");
  require(w.jitter_xy >= 0.0 && 2.0 * w.jitter_xy < w.spacing, "boundary.wall_jitter_xy",
          w.jitter_xy / sigma, "allowed range [0, spacing/2) in sigma (sites must not cross)");
  // A site jittered towards the interior must stay within the engine's wall layer of cells.
  require_range(w.jitter_z / sigma, 0.0, 0.5, "boundary.wall_jitter_z", "sigma");
  const Vec3 L_box = s.box_lengths() / sigma;
  if (w.gap > 0.0) {
    require(L_box[0] > 0.0, "particles.solid_fraction", s.particles.solid_fraction,
            "is below the wall layers' own share of the gap; raise it or widen the gap");
  }
  for (int d = 0; d < 3; ++d)
    require(L_box[d] >= 4.0, "particles.count", static_cast<double>(s.particles.count),
            "gives a box edge of " + format_value(L_box[d]) +
                " sigma between these walls; the engines need at least 4 sigma per edge");
  if (s.initial.placement == Placement::kFccMelt && s.initial.from.empty()) {
    // The lattice fills the slab that keeps every centre clear of the wall particles.
    const double clear = 0.5 * (1.0 + w.diameter / sigma) + w.jitter_z / sigma;
    const double h = L_box[2] - 2.0 * clear;
    const double n = static_cast<double>(s.particles.count);
    const double phi_slab = h > 0.0 ? n * kPi / (6.0 * L_box[0] * L_box[1] * h) : 1.0;
    const double phi_max =
        h > 0.0 ? fcc_layout(s.particles.count, {L_box[0], L_box[1], h}).max_solid_fraction : 0.0;
    require(phi_slab <= phi_max, "particles.solid_fraction", s.particles.solid_fraction,
            "the FCC-melt initial state between these walls reaches at most phi = " +
                format_value(phi_max) + " inside the gap (the grains alone fill " +
                format_value(phi_slab) + ")");
    require_range(s.initial.melt_collisions_per_particle, 0.0, L::kMaxMeltCollisions,
                  "initial.melt_collisions_per_particle");
  }
}

}  // namespace

double Scene::shear_rate() const {
  if (const auto* le = std::get_if<LeesEdwards>(&boundary)) return le->shear_rate;
  if (const auto* w = std::get_if<Walls>(&boundary)) {
    const double lz = box_lengths()[2];
    return lz > 0.0 ? (w->top_velocity - w->bottom_velocity) / lz : 0.0;
  }
  return 0.0;
}

Vec3 Scene::gravity() const {
  if (const auto* g = std::get_if<UniformGravity>(&body_force)) return g->g;
  return Vec3::Zero();
}

Vec3 Scene::box_lengths() const {
  const auto& p = particles;
  const auto& a = p.box_aspect;
  const double grains = static_cast<double>(p.count) * kPi * p.diameter * p.diameter * p.diameter / 6.0;
  const auto* walls = std::get_if<Walls>(&boundary);
  if (walls == nullptr) {
    const double volume = static_cast<double>(p.count) * kPi * p.diameter * p.diameter *
                          p.diameter / (6.0 * p.solid_fraction);
    const double c = std::cbrt(volume / (a[0] * a[1] * a[2]));
    return {c * a[0], c * a[1], c * a[2]};
  }
  // Hemisphere volume of both walls per unit wall area: 2 (pi sigma_w^3/12) / spacing^2.
  const double sw = walls->diameter, sp = walls->spacing;
  const double per_area = (sp > 0.0) ? kPi * sw * sw * sw / (6.0 * sp * sp) : 0.0;
  if (walls->gap > 0.0) {
    // phi Lx Ly Lz = grains + per_area Lx Ly, with Lx : Ly = a[0] : a[1].
    const double lz = walls->gap;
    const double area = grains / (p.solid_fraction * lz - per_area);
    if (!(area > 0.0)) return {0.0, 0.0, lz};  // validate() reports it
    const double lx = std::sqrt(area * a[0] / a[1]);
    return {lx, area / lx, lz};
  }
  // Edges s a: phi a0 a1 a2 s^3 = grains + per_area a0 a1 s^2. The fixed point iteration
  // s <- cbrt((grains / (a0 a1) + per_area s^2) / (phi a2)) contracts (its slope is
  // 2/3 per_area / (phi a2 s) < 1 for any box that holds more than one layer).
  double s = std::cbrt(grains / (p.solid_fraction * a[0] * a[1] * a[2]));
  for (int it = 0; it < 200; ++it) {
    const double next =
        std::cbrt((grains / (a[0] * a[1]) + per_area * s * s) / (p.solid_fraction * a[2]));
    if (std::abs(next - s) <= 1e-15 * s) {
      s = next;
      break;
    }
    s = next;
  }
  return {s * a[0], s * a[1], s * a[2]};
}

UnitSystem reduced_units(const Scene& scene) {
  UnitSystem u;
  u.length = scene.particles.diameter;
  u.mass = scene.particles.mass;
  const double g = scene.shear_rate();
  const double grav = scene.gravity().norm();
  if (g > 0.0) {
    u.time = 1.0 / g;
  } else if (scene.initial.temperature > 0.0) {
    u.time = scene.particles.diameter / std::sqrt(scene.initial.temperature);
  } else if (grav > 0.0) {
    u.time = std::sqrt(scene.particles.diameter / grav);
  } else {
    u.time = 1.0;
  }
  return u;
}

double sample_interval(const Scene& scene) {
  const UnitSystem u = reduced_units(scene);
  double dt = scene.output.sample_interval / u.time;
  if (dt <= 0.0) {
    dt = 0.1;
    const double prod = scene.run.duration / u.time;
    if (prod > 0.0) dt = std::min(dt, prod / kDefaultProductionSamples);
  }
  return dt;
}

void validate(const Scene& s) {
  namespace L = limits;
  require(s.version == kSceneSchemaVersion, "version", s.version,
          "only schema version " + std::to_string(kSceneSchemaVersion) + " is supported");
  const auto& p = s.particles;
  require(p.count >= 2, "particles.count", static_cast<double>(p.count), "must be an integer >= 2");
  require(p.count <= 100'000'000, "particles.count", static_cast<double>(p.count), "must be <= 1e8");
  require_range(p.diameter, L::kMinDiameter, L::kMaxDiameter, "particles.diameter", "m");
  // The mass is checked through the density it implies (equal for either spelling).
  require_range(p.density, L::kMinDensity, L::kMaxDensity, "particles.density", "kg/m^3");
  require(p.mass > 0.0 && std::isfinite(p.mass), "particles.mass", p.mass,
          "must be > 0 (give particles.density or particles.mass)");
  require(p.kappa > 0.0 && p.kappa <= 2.0 / 3.0, "particles.kappa", p.kappa,
          "allowed range (0, 2/3] (2/5 uniform sphere, 2/3 thin shell)");
  require(p.solid_fraction >= L::kMinSolidFraction && p.solid_fraction < kPi / std::sqrt(18.0),
          "particles.solid_fraction", p.solid_fraction,
          "allowed range [" + format_value(L::kMinSolidFraction) + ", 0.7405)");
  for (int d = 0; d < 3; ++d)
    require(p.box_aspect[d] > 0.0 && std::isfinite(p.box_aspect[d]), "particles.box_aspect",
            p.box_aspect[d], "entries must be finite and > 0");
  const double aspect_ratio = std::max({p.box_aspect[0], p.box_aspect[1], p.box_aspect[2]}) /
                              std::min({p.box_aspect[0], p.box_aspect[1], p.box_aspect[2]});
  require(aspect_ratio <= L::kMaxBoxAspectRatio, "particles.box_aspect", aspect_ratio,
          "largest / smallest entry must be <= " + format_value(L::kMaxBoxAspectRatio));
  require(!p.species.empty() && p.species.size() <= 255, "particles.species",
          static_cast<double>(p.species.size()), "needs 1..255 labels");

  if (const auto* le = std::get_if<LeesEdwards>(&s.boundary)) {
    require(le->shear_rate > 0.0 && std::isfinite(le->shear_rate), "boundary.shear_rate",
            le->shear_rate, "must be > 0 1/s for Lees-Edwards");
    require_range(le->shear_rate, L::kMinShearRate, L::kMaxShearRate, "boundary.shear_rate", "1/s");
  }
  const auto& init = s.initial;
  if (init.temperature != 0.0 || init.velocity == VelocityInit::kMaxwell) {
    require(init.temperature > 0.0 && init.temperature <= L::kMaxTemperature,
            "initial.temperature", init.temperature,
            "allowed range (0, " + format_value(L::kMaxTemperature) +
                "] m^2/s^2 (needed for Maxwellian velocities)");
  }
  // Time units from here on: 1/gamma_dot, or sigma/sqrt(theta) (both checked above).
  const double tu = reduced_units(s).time;
  auto require_time = [&](double v, double lo_units, const std::string& key,
                          const std::string& note = "") {
    std::string units = "(";
    units += format_value(L::kMaxRunLength);
    units += " time units";
    units += note;
    units += ")";
    require_range(v, lo_units * tu, L::kMaxRunLength * tu, key, "s", units);
  };

  std::visit(
      [&](const auto& r) {
        using R = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<R, ConstantRestitution>) {
          require(r.e >= 0.0 && r.e <= 1.0, "collision.e", r.e, "allowed range [0, 1]");
        } else {
          require(r.e0 >= 0.0 && r.e0 <= 1.0, "collision.e0", r.e0, "allowed range [0, 1]");
          require(r.v0 > 0.0, "collision.V0", r.v0, "must be > 0 (omit V0 for constant e)");
          require_range(r.v0, L::kMinSpeed, L::kMaxSpeed, "collision.V0", "m/s");
        }
      },
      s.restitution);
  if (const auto* rw = std::get_if<RoughWalton>(&s.tangential)) {
    require(rw->mu >= 0.0 && rw->mu <= L::kMaxFriction, "collision.mu", rw->mu,
            "allowed range [0, " + format_value(L::kMaxFriction) + "]");
    require(rw->beta0 >= -1.0 && rw->beta0 <= 1.0, "collision.beta0", rw->beta0,
            "allowed range [-1, 1]");
  }
  require_range(s.collapse.tc, 0.0, L::kMaxCollapseWindow * tu, "collision.tc", "s",
                "(0 = off; at most one time unit)");

  if (const auto* g = std::get_if<UniformGravity>(&s.body_force)) {
    require_range(g->g.norm(), 0.0, L::kMaxGravity, "gravity", "m/s^2");
    // In a periodic image stack nothing holds the grains up: gravity needs walls.
    require(g->g.norm() == 0.0 || s.bounded(), "gravity", g->g.norm(),
            "needs boundary.type = \"walls\" (in a periodic box nothing holds the grains up)");
  }

  if (const auto* w = std::get_if<Walls>(&s.boundary)) validate_walls(s, *w);
  // Grains coming to rest on a wall under gravity bounce ever faster with any e < 1 (inelastic
  // collapse; the e(Vn) law tends to 1 too slowly to stop it): the TC model is required there.
  const bool dissipative = std::visit(
      [](const auto& r) {
        if constexpr (std::is_same_v<std::decay_t<decltype(r)>, ConstantRestitution>) {
          return r.e < 1.0;
        } else {
          return r.e0 < 1.0;
        }
      },
      s.restitution);
  if (s.gravity().norm() > 0.0 && dissipative && s.engine == EngineKind::kEdmd)
    require(s.collapse.tc > 0.0, "collision.tc", s.collapse.tc,
            "must be > 0 with gravity and e < 1 (TC model: grains at rest on a wall collapse "
            "inelastically otherwise); e.g. tc = " + format_value(0.01 * tu) +
                " s, 0.01 time units");

  if (!init.from.empty()) {
    // A hand-over (initial.from, io/handover.hpp): the placement keys are not used.
  } else if (init.placement == Placement::kFccMelt && !s.bounded()) {
    const double phi_max = fcc_layout(p.count, p.box_aspect).max_solid_fraction;
    require(p.solid_fraction <= phi_max, "particles.solid_fraction", p.solid_fraction,
            "the FCC-melt initial state reaches at most " + format_value(phi_max) +
                " for this N and box aspect");
    require_range(init.melt_collisions_per_particle, 0.0, L::kMaxMeltCollisions,
                  "initial.melt_collisions_per_particle");
  } else if (init.placement == Placement::kRandom) {
    require(p.solid_fraction <= 0.30, "particles.solid_fraction", p.solid_fraction,
            "random sequential addition reaches at most 0.30 here; use initial.placement = "
            "\"random_dense\" or \"fcc_melt\"");
  } else if (init.placement == Placement::kRandomDense) {
    // The soft-sphere quench slows near the jamming density of a fast quench (~0.64): 0.63
    // takes ~1e4 steps at N = 4000, 0.64 does not clear its overlaps.
    require(p.solid_fraction <= L::kMaxRandomDense, "particles.solid_fraction", p.solid_fraction,
            "a random dense packing reaches at most " + format_value(L::kMaxRandomDense) +
                " (jamming of a fast quench near 0.64); use initial.placement = \"fcc_melt\"");
  }
  if (init.velocity == VelocityInit::kPaperShear) {
    require(s.shear_rate() > 0.0, "initial.velocity", 0.0,
            "\"paper_shear\" needs a shear rate (Lees-Edwards, or walls at different speeds); "
            "use \"maxwell\" with a temperature");
    require_range(init.noise, 0.0, L::kMaxNoise, "initial.noise");
  }

  const auto& r = s.run;
  require_time(r.duration, 0.0, "run.duration", "; 0 = no duration rule");
  require_time(r.equilibration, 0.0, "run.equilibration");
  require(r.max_events >= 0, "run.max_events", static_cast<double>(r.max_events), "must be >= 0");
  require_range(r.collisions_per_particle, 0.0, L::kMaxCollisionsPerParticle,
                "run.collisions_per_particle", "", "(0 = no such rule)");
  require(r.duration > 0.0 || r.max_events > 0 || r.collisions_per_particle > 0.0, "run.duration",
          r.duration,
          "give run.duration (or run.duration_strain), run.max_events or "
          "run.collisions_per_particle");
  const auto& o = s.output;
  if (o.sample_interval != 0.0) {
    require_time(o.sample_interval, L::kMinSampleInterval, "output.sample_interval",
                 "; 0 = automatic");
    if (r.duration > 0.0) {
      require(o.sample_interval <= r.duration * (1.0 + 1e-12), "output.sample_interval", o.sample_interval,
              "must be <= run.duration = " + format_value(r.duration) +
                  " s, or no production sample is taken");
      require((r.duration + r.equilibration) / o.sample_interval <= L::kMaxSamples,
              "output.sample_interval", o.sample_interval,
              "gives more than " + format_value(L::kMaxSamples) + " samples for this run");
    }
  }
  if (o.wall_stress_interval != 0.0) {
    require(s.bounded(), "output.wall_stress_interval", o.wall_stress_interval,
            "needs boundary.type = \"walls\"");
    require_time(o.wall_stress_interval, L::kMinSampleInterval, "output.wall_stress_interval",
                 "; 0 = the sample interval");
    if (r.duration > 0.0)
      require((r.duration + r.equilibration) / o.wall_stress_interval <= L::kMaxSamples,
              "output.wall_stress_interval", o.wall_stress_interval,
              "gives more than " + format_value(L::kMaxSamples) + " bins for this run");
  }
  require_time(o.snapshot_interval, 0.0, "output.snapshot_interval", "; 0 = final frame only");
  require_time(o.checkpoint_interval, 0.0, "output.checkpoint_interval", "; 0 = final only");
  require_range(o.progress_interval_s, 0.0, L::kMaxProgressInterval, "output.progress_interval",
                "s");
  require(o.block_count >= 2 && o.block_count <= 10000, "output.blocks", o.block_count,
          "allowed range [2, 10000]");
}

}  // namespace granular::core
