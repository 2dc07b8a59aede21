#include "sim/io/scene_file.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"

namespace granular::io {
namespace {

using core::SceneError;

/// SI factor of each accepted unit, by dimension.
const std::map<std::string, std::map<std::string, double>>& unit_table() {
  static const std::map<std::string, std::map<std::string, double>> kTable = {
      {"length", {{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}, {"um", 1e-6}}},
      {"time", {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"min", 60.0}, {"h", 3600.0}}},
      {"mass", {{"kg", 1.0}, {"g", 1e-3}, {"mg", 1e-6}}},
      {"density", {{"kg/m^3", 1.0}, {"g/cm^3", 1e3}}},
      {"rate", {{"1/s", 1.0}, {"Hz", 1.0}}},
      {"velocity", {{"m/s", 1.0}, {"cm/s", 1e-2}, {"mm/s", 1e-3}}},
      {"acceleration", {{"m/s^2", 1.0}}},
      {"specific_energy", {{"m^2/s^2", 1.0}, {"J/kg", 1.0}}},
      {"stiffness", {{"kg/s^2", 1.0}, {"N/m", 1.0}}},
      {"damping", {{"kg/s", 1.0}, {"N*s/m", 1.0}}},
      {"hertz_stiffness", {{"Pa*m^0.5", 1.0}, {"N/m^1.5", 1.0}}},
      {"force", {{"N", 1.0}}},
  };
  return kTable;
}

std::string describe(const toml::node& n) {
  std::ostringstream s;
  if (n.is_string()) {
    s << '"' << n.as_string()->get() << '"';
  } else {
    n.visit([&](const auto& v) { s << v; });
  }
  return s.str();
}

/// A view of one TOML table that remembers which keys were read, so leftovers are errors.
class Section {
 public:
  Section(const toml::table* t, std::string prefix) : table_(t), prefix_(std::move(prefix)) {}

  [[nodiscard]] bool has(const std::string& k) const { return table_ && table_->contains(k); }
  [[nodiscard]] std::string key(const std::string& k) const {
    return prefix_.empty() ? k : prefix_ + "." + k;
  }

  const toml::node* get(const std::string& k) {
    used_.insert(k);
    return table_ ? table_->get(k) : nullptr;
  }

  double number(const std::string& k, double fallback) {
    const toml::node* n = get(k);
    if (!n) return fallback;
    if (auto v = n->value<double>()) return *v;
    throw SceneError(key(k), describe(*n), "must be a number");
  }
  double required_number(const std::string& k) {
    if (!has(k)) throw SceneError(key(k), "(missing)", "is required (a number)");
    return number(k, 0.0);
  }
  std::int64_t integer(const std::string& k, std::int64_t fallback) {
    const toml::node* n = get(k);
    if (!n) return fallback;
    if (auto v = n->value_exact<std::int64_t>()) return *v;
    throw SceneError(key(k), describe(*n), "must be an integer");
  }
  /// An integer in [lo, hi], checked before any narrowing (4294967298 is not 2).
  std::int64_t integer(const std::string& k, std::int64_t fallback, std::int64_t lo,
                       std::int64_t hi) {
    const std::int64_t v = integer(k, fallback);
    if (v < lo || v > hi)
      throw SceneError(key(k), std::to_string(v),
                       "allowed range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  std::string string(const std::string& k, const std::string& fallback,
                     const std::vector<std::string>& allowed = {}) {
    const toml::node* n = get(k);
    if (!n) return fallback;
    auto v = n->value_exact<std::string>();
    if (!v) throw SceneError(key(k), describe(*n), "must be a string");
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), *v) == allowed.end()) {
      std::string a = "allowed values:";
      for (const auto& x : allowed) a += " \"" + x + "\"";
      throw SceneError(key(k), '"' + *v + '"', a);
    }
    return *v;
  }
  /// A dimensional value "<number> <unit>", converted to SI. Bare numbers are errors, except 0.
  double quantity(const std::string& k, const std::string& dimension, double fallback) {
    const toml::node* n = get(k);
    if (!n) return fallback;
    if (auto v = n->value_exact<std::string>()) return parse_quantity(key(k), *v, dimension);
    if (auto v = n->value<double>(); v && *v == 0.0) return 0.0;
    std::string units;
    for (const auto& [u, f] : unit_table().at(dimension)) units += " \"" + u + "\"";
    throw SceneError(key(k), describe(*n),
                     "needs a unit, e.g. \"" + describe(*n) + " " +
                         unit_table().at(dimension).begin()->first + "\" (" + dimension +
                         " units:" + units + ")");
  }
  std::vector<std::string> strings(const std::string& k, std::vector<std::string> fallback) {
    const toml::node* n = get(k);
    if (!n) return fallback;
    const toml::array* a = n->as_array();
    if (!a) throw SceneError(key(k), describe(*n), "must be an array of strings");
    std::vector<std::string> out;
    for (const auto& e : *a) {
      auto s = e.value_exact<std::string>();
      if (!s) throw SceneError(key(k), describe(*n), "must be an array of strings");
      out.push_back(*s);
    }
    return out;
  }
  std::array<double, 3> triple(const std::string& k, std::array<double, 3> fallback) {
    const toml::node* n = get(k);
    if (!n) return fallback;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) throw SceneError(key(k), describe(*n), "must be [x, y, z] numbers");
    std::array<double, 3> out{};
    for (std::size_t i = 0; i < 3; ++i) {
      auto v = (*a)[i].value<double>();
      if (!v) throw SceneError(key(k), describe(*n), "must be [x, y, z] numbers");
      out[i] = *v;
    }
    return out;
  }
  Section sub(const std::string& k) {
    const toml::node* n = get(k);
    if (n && !n->is_table()) throw SceneError(key(k), describe(*n), "must be a table [" + key(k) + "]");
    return Section(n ? n->as_table() : nullptr, key(k));
  }
  /// Throws on the first key that was never read.
  void finish() const {
    if (!table_) return;
    for (const auto& [k, v] : *table_) {
      const std::string name(k.str());
      if (!used_.count(name)) {
        std::string allowed = "unknown key; known keys here:";
        for (const auto& u : used_) allowed += " " + u;
        throw SceneError(key(name), describe(v), allowed);
      }
    }
  }

 private:
  const toml::table* table_;
  std::string prefix_;
  std::set<std::string> used_;
};

/// [boundary] of type "walls" (core::Walls). The particles section must be read already: the
/// gap (sigma_star) and the wall speeds (from an apparent shear_rate) need sigma and the box.
core::Walls read_walls(Section& b, const core::Scene& s) {
  const double sigma = s.particles.diameter;
  core::Walls w;
  w.diameter = b.quantity("wall_diameter", "length", sigma);
  w.spacing = b.quantity("wall_spacing", "length", sigma);
  // Defaults: an irregular array (the paper's word) with sites displaced by up to a tenth of a
  // diameter in the plane and towards the interior.
  w.jitter_xy = b.quantity("wall_jitter_xy", "length", 0.1 * sigma);
  w.jitter_z = b.quantity("wall_jitter_z", "length", 0.1 * sigma);
  if (b.has("gap") && b.has("sigma_star"))
    throw SceneError(b.key("gap"), "(both)", "give either gap or sigma_star (= sigma / gap)");
  if (b.has("sigma_star")) {
    const double ss = b.number("sigma_star", 0.0);
    if (!(ss >= 1e-5 && ss <= 0.25))
      throw SceneError(b.key("sigma_star"), core::format_value(ss),
                       "allowed range [1e-5, 0.25] (sigma / gap; the gap is 4 to 1e5 sigma)");
    w.gap = sigma / ss;
  } else {
    w.gap = b.quantity("gap", "length", 0.0);
  }
  // Wall speeds: an apparent shear rate (symmetric walls, or a given bottom speed), or the two
  // speeds, or wall_velocity V_w for walls at -V_w and +V_w.
  const bool rate = b.has("shear_rate"), vw = b.has("wall_velocity"), top = b.has("top_velocity");
  if (static_cast<int>(rate) + static_cast<int>(vw) + static_cast<int>(top) != 1)
    throw SceneError(b.key("shear_rate"), rate || vw || top ? "(several)" : "(missing)",
                     "walls need exactly one of shear_rate (apparent, wall speed difference over "
                     "the gap), wall_velocity (walls at -V_w and +V_w) or top_velocity");
  if (vw) {
    if (b.has("bottom_velocity"))
      throw SceneError(b.key("bottom_velocity"), "(with wall_velocity)",
                       "wall_velocity sets both walls; give top_velocity instead");
    const double v = b.quantity("wall_velocity", "velocity", 0.0);
    w.top_velocity = v;
    w.bottom_velocity = -v;
  } else if (top) {
    w.top_velocity = b.quantity("top_velocity", "velocity", 0.0);
    w.bottom_velocity = b.quantity("bottom_velocity", "velocity", 0.0);
  } else {
    const double g = b.quantity("shear_rate", "rate", 0.0);
    if (!(g >= core::limits::kMinShearRate && g <= core::limits::kMaxShearRate))
      throw SceneError(b.key("shear_rate"), core::format_value(g) + " 1/s",
                       "allowed range [" + core::format_value(core::limits::kMinShearRate) +
                           " 1/s, " + core::format_value(core::limits::kMaxShearRate) + " 1/s]");
    core::Scene probe = s;
    probe.boundary = w;
    const double lz = probe.box_lengths()[2];
    if (b.has("bottom_velocity")) {
      w.bottom_velocity = b.quantity("bottom_velocity", "velocity", 0.0);
      w.top_velocity = w.bottom_velocity + g * lz;
    } else {
      w.top_velocity = 0.5 * g * lz;
      w.bottom_velocity = -w.top_velocity;
    }
  }
  // The top wall's drive: "velocity" (default) or "load" (DEM: constant load, spring-driven;
  // top_velocity is then the motor's speed).
  const std::string drive = b.string("top_wall", "velocity", {"velocity", "load"});
  if (drive == "load") {
    w.top_drive = core::WallDrive::kLoad;
    w.top_mass = b.quantity("top_mass", "mass", 0.0);
    const bool force = b.has("top_load"), weights = b.has("top_load_weights");
    if (force == weights)
      throw SceneError(b.key("top_load"), force ? "(both)" : "(missing)",
                       "a loaded top wall needs one of top_load (a force) or top_load_weights "
                       "(a multiple of the grains' weight N m g)");
    w.top_load = b.quantity("top_load", "force", 0.0);
    w.top_load_weights = b.number("top_load_weights", 0.0);
    w.spring_constant = b.quantity("spring_constant", "stiffness", 0.0);
  }
  // Checked here, not only in core::validate: durations in strain units need the shear rate
  // that the gap and the speeds give.
  core::validate_wall_motion(w, sigma);
  return w;
}

/// Top-level gravity: "9.81 m/s^2" (along -z) or a vector ["0 m/s^2", "0 m/s^2", "-9.81 m/s^2"].
core::Vec3 read_gravity(Section& top) {
  const toml::node* n = top.get("gravity");
  if (const toml::array* a = n->as_array()) {
    if (a->size() != 3)
      throw SceneError("gravity", describe(*n), "must be one magnitude or three components");
    core::Vec3 g;
    for (std::size_t i = 0; i < 3; ++i) {
      const auto text = (*a)[i].value_exact<std::string>();
      if (!text)
        throw SceneError("gravity", describe(*n), "components need units, e.g. \"-9.81 m/s^2\"");
      g[static_cast<int>(i)] = parse_quantity("gravity", *text, "acceleration");
    }
    return g;
  }
  const double g = top.quantity("gravity", "acceleration", 0.0);
  if (g < 0.0)
    throw SceneError("gravity", describe(*n),
                     "a single value is the magnitude along -z (>= 0); give a vector otherwise");
  return {0.0, 0.0, -g};
}

void apply_override(toml::table& root, const Override& ov) {
  const auto& [path, text] = ov;
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  if (parts.empty() || path.empty()) throw SceneError(path, text, "--set needs key=value");
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) {
      t->insert_or_assign(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table()) throw SceneError(path, text, "'" + parts[i] + "' is not a table");
    t = n->as_table();
  }
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert_or_assign("v", text);
  }
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}

core::Scene convert(const toml::table& root) {
  core::Scene s;
  Section top(&root, "");
  const std::int64_t version = top.integer("version", -1);
  if (version != core::kSceneSchemaVersion)
    throw SceneError("version", std::to_string(version),
                     "scene files must start with version = " +
                         std::to_string(core::kSceneSchemaVersion));
  s.version = core::kSceneSchemaVersion;
  s.name = top.string("name", "");
  const std::string engine = top.string("engine", "edmd", {"edmd", "dem"});
  s.engine = engine == "dem" ? core::EngineKind::kDem : core::EngineKind::kEdmd;
  const std::int64_t seed = top.integer("seed", 1);
  if (seed < 0) throw SceneError("seed", std::to_string(seed), "must be >= 0");
  s.seed = static_cast<std::uint64_t>(seed);

  // [particles]
  Section p = top.sub("particles");
  s.particles.count = p.integer("count", 0);
  if (s.particles.count <= 0)
    throw SceneError("particles.count", std::to_string(s.particles.count),
                     "is required, an integer >= 2");
  s.particles.diameter = p.quantity("diameter", "length", 0.0);
  if (!p.has("diameter")) throw SceneError("particles.diameter", "(missing)", "is required, e.g. \"4.8 mm\"");
  if (p.has("density") == p.has("mass"))
    throw SceneError("particles.density", "(missing)", "give exactly one of density or mass");
  const double sig = s.particles.diameter;
  // Checked here, not only in core::validate: the walls' gap and speeds are built from it.
  if (!(sig >= core::limits::kMinDiameter && sig <= core::limits::kMaxDiameter))
    throw SceneError("particles.diameter", core::format_value(sig) + " m",
                     "allowed range [" + core::format_value(core::limits::kMinDiameter) + " m, " +
                         core::format_value(core::limits::kMaxDiameter) + " m]");
  if (p.has("density")) {
    s.particles.density = p.quantity("density", "density", 0.0);
    s.particles.mass = s.particles.density * core::kPi * sig * sig * sig / 6.0;
  } else {
    s.particles.mass = p.quantity("mass", "mass", 0.0);
    s.particles.density = s.particles.mass * 6.0 / (core::kPi * sig * sig * sig);
  }
  s.particles.kappa = p.number("kappa", 0.4);
  s.particles.solid_fraction = p.required_number("solid_fraction");
  s.particles.box_aspect = p.triple("box_aspect", {1.0, 1.0, 1.0});
  s.particles.species = p.strings("species", {"light", "dark"});
  p.finish();

  // [collision]
  Section c = top.sub("collision");
  const std::string model = c.string("restitution", "constant", {"constant", "impact_velocity"});
  if (model == "constant") {
    // e defaults to e0 and V0 is read but unused, so `--set collision.restitution="constant"`
    // turns an impact-velocity scene into the paper's constant-e comparison run.
    const double e0 = c.number("e0", 1.0);
    (void)c.quantity("V0", "velocity", 0.5);
    s.restitution = core::ConstantRestitution{c.number("e", e0)};
  } else {
    s.restitution = core::ImpactVelocityRestitution{c.required_number("e0"),
                                                    c.quantity("V0", "velocity", 0.5)};
  }
  const std::string tang = c.string("tangential", "smooth", {"smooth", "rough"});
  if (tang == "rough") {
    s.tangential = core::RoughWalton{c.required_number("mu"), c.required_number("beta0")};
  }
  s.collapse.tc = c.quantity("tc", "time", 0.0);
  c.finish();

  // [boundary]
  Section b = top.sub("boundary");
  const std::string btype =
      b.string("type", "lees_edwards", {"lees_edwards", "periodic", "walls"});
  if (btype == "walls") {
    s.boundary = read_walls(b, s);
  } else if (btype == "lees_edwards") {
    // Checked here, not only in core::validate: every *_strain key below is converted with it,
    // and a missing or bad shear rate must be reported as such, not as a bad duration.
    if (!b.has("shear_rate"))
      throw SceneError(b.key("shear_rate"), "(missing)",
                       "is required for Lees-Edwards boundaries, e.g. \"2 1/s\"");
    const double rate = b.quantity("shear_rate", "rate", 0.0);
    if (!(rate >= core::limits::kMinShearRate && rate <= core::limits::kMaxShearRate))
      throw SceneError(b.key("shear_rate"), core::format_value(rate) + " 1/s",
                       "allowed range [" + core::format_value(core::limits::kMinShearRate) +
                           " 1/s, " + core::format_value(core::limits::kMaxShearRate) +
                           " 1/s] for Lees-Edwards");
    s.boundary = core::LeesEdwards{rate};
  } else {
    s.boundary = core::Periodic{};
  }
  b.finish();
  if (top.has("gravity")) s.body_force = core::UniformGravity{read_gravity(top)};
  const double gamma_dot = s.shear_rate();
  // Dimensionless strain t* = gamma_dot t is accepted wherever a duration is. A strain value is
  // range-checked here, under the key as written; core::validate checks the seconds.
  std::map<std::string, double> strain_given;  // "<section>.<key>" -> strain, for the strain spelling
  auto duration = [&](Section& sec, const std::string& k) -> double {
    const std::string ks = k + "_strain";
    if (sec.has(k) && sec.has(ks))
      throw SceneError(sec.key(k), "(both)", "give either " + k + " or " + ks + ", not both");
    if (sec.has(ks)) {
      const double strain = sec.number(ks, 0.0);
      if (gamma_dot <= 0.0 && strain != 0.0)
        throw SceneError(sec.key(ks), core::format_value(strain),
                         "needs a shear rate (Lees-Edwards, or walls moving at different speeds)");
      if (!(strain >= 0.0 && strain <= core::limits::kMaxRunLength))
        throw SceneError(sec.key(ks), core::format_value(strain),
                         "allowed range [0, " + core::format_value(core::limits::kMaxRunLength) +
                             "] strain units");
      strain_given[sec.key(k)] = strain;
      return gamma_dot > 0.0 ? strain / gamma_dot : 0.0;
    }
    return sec.quantity(k, "time", 0.0);
  };

  // [initial]
  Section in = top.sub("initial");
  const std::string place =
      in.string("placement", "fcc_melt", {"fcc_melt", "random", "random_dense"});
  s.initial.placement = place == "random"         ? core::Placement::kRandom
                        : place == "random_dense" ? core::Placement::kRandomDense
                                                  : core::Placement::kFccMelt;
  s.initial.melt_collisions_per_particle = in.number("melt_collisions_per_particle", 20.0);
  const std::string vel = in.string("velocity", gamma_dot > 0.0 ? "paper_shear" : "maxwell",
                                    {"paper_shear", "maxwell"});
  s.initial.velocity =
      vel == "maxwell" ? core::VelocityInit::kMaxwell : core::VelocityInit::kPaperShear;
  s.initial.noise = in.number("noise", 0.08);
  s.initial.temperature = in.quantity("temperature", "specific_energy", 0.0);
  const std::string col = in.string("colouring", "halves", {"halves", "single"});
  s.initial.colouring = col == "single" ? core::Colouring::kSingle : core::Colouring::kHalves;
  s.initial.from = in.string("from", "");
  s.initial.from_units = in.string("from_units", "reduced", {"reduced", "si"}) == "si"
                             ? core::InitialState::FileUnits::kSi
                             : core::InitialState::FileUnits::kReduced;
  in.finish();

  // [run]
  Section r = top.sub("run");
  s.run.duration = duration(r, "duration");
  s.run.equilibration = duration(r, "equilibration");
  s.run.max_events = r.integer("max_events", 0);
  s.run.collisions_per_particle = r.number("collisions_per_particle", 0.0);
  r.finish();

  // [output]
  Section o = top.sub("output");
  s.output.sample_interval = duration(o, "sample_interval");
  s.output.snapshot_interval = duration(o, "snapshot_interval");
  s.output.checkpoint_interval = duration(o, "checkpoint_interval");
  s.output.wall_stress_interval = duration(o, "wall_stress_interval");
  s.output.progress_interval_s = o.quantity("progress_interval", "time", 2.0);
  s.output.block_count = static_cast<int>(o.integer("blocks", s.output.block_count, 2, 10000));
  o.finish();
  if (const auto it = strain_given.find("output.wall_stress_interval");
      it != strain_given.end() && it->second != 0.0 &&
      it->second < core::limits::kMinSampleInterval)
    throw SceneError("output.wall_stress_interval_strain", core::format_value(it->second),
                     "allowed range [" + core::format_value(core::limits::kMinSampleInterval) +
                         ", " + core::format_value(core::limits::kMaxRunLength) +
                         "] strain units (0 = the sample interval)");
  // The sample interval against the run, under the strain key when it was written so
  // (core::validate repeats these checks in seconds).
  if (const auto it = strain_given.find("output.sample_interval");
      it != strain_given.end() && it->second != 0.0) {
    const double strain = it->second;
    const std::string key = "output.sample_interval_strain";
    if (strain < core::limits::kMinSampleInterval)
      throw SceneError(key, core::format_value(strain),
                       "allowed range [" + core::format_value(core::limits::kMinSampleInterval) +
                           ", " + core::format_value(core::limits::kMaxRunLength) +
                           "] strain units (0 = automatic)");
    const double duration_strain = s.run.duration * gamma_dot;
    if (s.run.duration > 0.0 && strain > duration_strain * (1.0 + 1e-12))
      throw SceneError(key, core::format_value(strain),
                       "must be <= the run's duration (" + core::format_value(duration_strain) +
                           " strain units), or no production sample is taken");
    if (s.run.duration > 0.0 &&
        (s.run.duration + s.run.equilibration) * gamma_dot / strain > core::limits::kMaxSamples)
      throw SceneError(key, core::format_value(strain),
                       "gives more than " + core::format_value(core::limits::kMaxSamples) +
                           " samples for this run");
  }

  // [dem]
  Section d = top.sub("dem");
  auto& dp = s.dem;
  dp.normal_model = d.string("normal_model", dp.normal_model, {"linear", "hertz"});
  dp.tangential_model =
      d.string("tangential_model", dp.tangential_model, {"none", "viscous_coulomb", "eq20", "mindlin"});
  dp.integrator = d.string("integrator", dp.integrator, {"verlet", "dopri5"});
  dp.kn = d.quantity("kn", "stiffness", dp.kn);
  dp.gamma_n = d.quantity("gamma_n", "rate", dp.gamma_n);
  dp.gamma_s = d.quantity("gamma_s", "rate", dp.gamma_s);
  dp.hertz_kn = d.quantity("hertz_kn", "hertz_stiffness", dp.hertz_kn);
  dp.hertz_gn_a1 = d.quantity("hertz_gn_a1", "damping", dp.hertz_gn_a1);
  dp.hertz_gn_p1 = d.number("hertz_gn_p1", dp.hertz_gn_p1);
  dp.hertz_gn_a2 = d.quantity("hertz_gn_a2", "damping", dp.hertz_gn_a2);
  dp.hertz_gn_p2 = d.number("hertz_gn_p2", dp.hertz_gn_p2);
  dp.hertz_gn_v0 = d.quantity("hertz_gn_v0", "velocity", dp.hertz_gn_v0);
  dp.hertz_damping = d.string("hertz_damping", dp.hertz_damping, {"impact_velocity", "restitution"});
  dp.restitution = d.number("restitution", dp.restitution);
  dp.tangential_damping_ratio = d.number("tangential_damping_ratio", dp.tangential_damping_ratio);
  dp.poisson_ratio = d.number("poisson_ratio", dp.poisson_ratio);
  dp.mu = d.number("mu", dp.mu);
  dp.dt = d.quantity("dt", "time", dp.dt);
  dp.dt_fraction_of_tc = d.number("dt_fraction_of_tc", dp.dt_fraction_of_tc);
  dp.rtol = d.number("rtol", dp.rtol);
  dp.atol = d.number("atol", dp.atol);
  dp.skin = d.number("skin", dp.skin);
  dp.max_overlap = d.number("max_overlap", dp.max_overlap);
  dp.threads = static_cast<int>(d.integer("threads", dp.threads, 1, 1024));
  d.finish();

  top.finish();
  return s;
}

}  // namespace

double parse_quantity(const std::string& key, const std::string& text, const std::string& dimension) {
  const auto& table = unit_table().at(dimension);
  std::istringstream in(text);
  double value = 0.0;
  std::string unit, rest;
  if (!(in >> value))
    throw SceneError(key, '"' + text + '"', "expected \"<number> <unit>\" with a finite number");
  in >> unit;
  in >> rest;
  std::string units;
  for (const auto& [u, f] : table) units += " \"" + u + "\"";
  if (unit.empty() || !rest.empty())
    throw SceneError(key, '"' + text + '"', "needs exactly one " + dimension + " unit:" + units);
  auto it = table.find(unit);
  if (it == table.end())
    throw SceneError(key, '"' + text + '"', "unit '" + unit + "' is not a " + dimension + " unit:" + units);
  if (!std::isfinite(value)) throw SceneError(key, '"' + text + '"', "must be finite");
  return value * it->second;
}

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError(text, "", "--set expects key=value, e.g. particles.solid_fraction=0.3");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

core::Scene parse_scene(const std::string& toml_text, const std::vector<Override>& overrides,
                        const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << origin << ":" << e.source().begin.line << ":" << e.source().begin.column << ": "
      << e.description();
    throw std::runtime_error(m.str());
  }
  for (const auto& ov : overrides) apply_override(root, ov);
  core::Scene s = convert(root);
  std::ostringstream text;
  text << root;
  s.source_text = text.str();
  core::validate(s);
  return s;
}

core::Scene load_scene(const std::string& path, const std::vector<Override>& overrides) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open scene file '" + path + "'");
  std::stringstream buf;
  buf << f.rdbuf();
  return parse_scene(buf.str(), overrides, path);
}

}  // namespace granular::io
