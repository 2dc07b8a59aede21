#include "compare/validation/case_file.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "sim/io/scene_file.hpp"

namespace granular::compare::validation {
namespace {

namespace fs = std::filesystem;

/// TOML text of one value (as it would appear after "key = ").
std::string value_text(const toml::node& n) {
  toml::table t;
  t.insert_or_assign("v", n);
  std::ostringstream s;
  s << t;
  std::string text = s.str();
  const auto eq = text.find('=');
  text = eq == std::string::npos ? text : text.substr(eq + 1);
  const auto b = text.find_first_not_of(" \t\n");
  const auto e = text.find_last_not_of(" \t\n");
  return b == std::string::npos ? "" : text.substr(b, e - b + 1);
}

/// A view of one table that remembers the keys read, so that leftovers are reported.
class Section {
 public:
  Section(const toml::table* t, std::string prefix, const std::string& file)
      : table_(t), prefix_(std::move(prefix)), file_(file) {}

  [[nodiscard]] bool has(const std::string& k) const { return table_ && table_->contains(k); }
  [[nodiscard]] bool exists() const { return table_ != nullptr; }
  [[nodiscard]] const toml::table* table() const { return table_; }

  [[noreturn]] void fail(const std::string& k, const std::string& what) const {
    throw CaseFileError(file_ + ": key '" + key(k) + "': " + what);
  }
  [[nodiscard]] std::string key(const std::string& k) const {
    return prefix_.empty() ? k : prefix_ + "." + k;
  }
  const toml::node* get(const std::string& k) {
    used_.insert(k);
    return table_ ? table_->get(k) : nullptr;
  }
  std::string string(const std::string& k, const std::optional<std::string>& fallback,
                     const std::vector<std::string>& allowed = {}) {
    const toml::node* n = get(k);
    if (!n) {
      if (!fallback) fail(k, "is required (a string)");
      return *fallback;
    }
    auto v = n->value_exact<std::string>();
    if (!v) fail(k, "must be a string, got " + value_text(*n));
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), *v) == allowed.end()) {
      std::string a;
      for (const auto& x : allowed) a += " " + x;
      fail(k, "\"" + *v + "\" is not one of:" + a);
    }
    return *v;
  }
  std::optional<double> number(const std::string& k) {
    const toml::node* n = get(k);
    if (!n) return std::nullopt;
    auto v = n->value<double>();
    if (!v || n->is_boolean()) fail(k, "must be a number, got " + value_text(*n));
    return *v;
  }
  std::vector<double> numbers(const std::string& k) {
    const toml::node* n = get(k);
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a) fail(k, "must be an array of numbers");
    std::vector<double> out;
    for (const auto& e : *a) {
      auto v = e.value<double>();
      if (!v || e.is_boolean()) fail(k, "must be an array of numbers");
      out.push_back(*v);
    }
    return out;
  }
  Section sub(const std::string& k) {
    const toml::node* n = get(k);
    if (n && !n->is_table()) fail(k, "must be a table [" + key(k) + "]");
    return Section(n ? n->as_table() : nullptr, key(k), file_);
  }
  void finish() const {
    if (!table_) return;
    for (const auto& [k, v] : *table_) {
      const std::string name(k.str());
      if (used_.count(name)) continue;
      std::string known;
      for (const auto& u : used_) known += " " + u;
      throw CaseFileError(file_ + ": unknown key '" + key(name) + "' (known keys here:" + known +
                          ")");
    }
  }

 private:
  const toml::table* table_;
  std::string prefix_;
  std::string file_;
  std::set<std::string> used_;
};

/// Flattens nested override tables into dotted keys with TOML value texts.
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) {
      flatten(*sub, key, out);
    } else {
      out.emplace_back(key, value_text(v));
    }
  }
}

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw CaseFileError("cannot open case file '" + path + "'");
  std::stringstream buf;
  buf << f.rdbuf();
  return buf.str();
}

Reference parse_reference(Section& r, const std::string& file) {
  const std::string type = r.string("type", std::nullopt, {"theory", "published", "case", "measured"});
  if (type == "theory") {
    TheoryReference t;
    t.function = r.string("function", std::nullopt);
    Section a = r.sub("args");
    if (a.exists()) {
      for (const auto& [k, v] : *a.table()) {
        const std::string key(k.str());
        a.get(key);
        if (v.is_table() || v.is_array()) a.fail(key, "theory arguments must be scalars");
        auto s = v.value_exact<std::string>();
        t.args[key] = s ? *s : value_text(v);
      }
    }
    a.finish();
    return t;
  }
  if (type == "published") {
    PublishedReference p;
    p.value = r.number("value");
    p.error = r.number("error").value_or(0.0);
    if (r.has("range")) {
      const std::vector<double> range = r.numbers("range");
      if (range.size() != 2 || !(range[0] <= range[1])) r.fail("range", "must be [low, high], low <= high");
      p.low = range[0];
      p.high = range[1];
    }
    if (p.value.has_value() == p.low.has_value())
      r.fail("value", "give exactly one of value or range");
    if (p.error < 0.0) r.fail("error", "must be >= 0");
    p.source = r.string("source", std::nullopt);
    if (p.source.empty()) r.fail("source", "must name the source of the published value");
    return p;
  }
  if (type == "case") {
    CaseReference c;
    c.case_name = r.string("case", std::nullopt);
    c.observable = r.string("observable", std::string{}, {});
    if (!c.observable.empty()) {
      const auto& names = observable_names();
      if (std::find(names.begin(), names.end(), c.observable) == names.end())
        r.fail("observable", "unknown observable \"" + c.observable + "\"");
    }
    return c;
  }
  MeasuredReference m;
  m.observable = r.string("observable", std::nullopt, observable_names());
  m.factor = r.number("factor").value_or(1.0);
  (void)file;
  return m;
}

}  // namespace

const std::vector<std::string>& observable_names() {
  static const std::vector<std::string> kNames = {
      "T_star",          // trace/3 of the peculiar-velocity second moment
      "T_star_xx",       // flow component
      "T_star_yy",       // vorticity component
      "T_star_zz",       // gradient component (the paper's T_z*)
      "T_star_rot",      // rotational temperature Theta*
      "P_star_xz",       // shear stress (negative)
      "P_star_zz",       // gradient normal stress
      "pressure_star",   // tr P*/3
      "omega_y_star",    // mean spin about the vorticity axis / gamma_dot
      "D_star_z",        // gradient self-diffusion from the MSD (Einstein fit)
      "Q6",              // bond order of the whole box
      "Q6_sqrtNb",       // Q6 sqrt(N_b)
      "mixing_D_star",   // D* from the decay of the slowest mixing mode
      "free_time_alpha", // power-law exponent of the free-time PDF tail
      "mean_free_time_star",
      "pdf_slope_cz",    // ln(-ln p) slope of the gradient peculiar-velocity PDF
      // Between walls (summary.json "walls"): the mean stress on each wall, its effective
      // friction -P_xz/P_zz, and the walls' power against the dissipation rate.
      "wall_P_star_zz_bottom", "wall_P_star_zz_top", "wall_P_star_xz_bottom",
      "wall_P_star_xz_top", "wall_friction_bottom", "wall_friction_top", "wall_power_in_star",
      "wall_dissipation_star",
      "wall_T_ratio",    // T* of the wall layers over the central layers (Fig. 10: > 1)
      "wall_slip_star",  // wall layer's speed beyond the no-slip line, over the speed difference
      "local_shear_rate_star",  // slope of V_x over the central half of the gap / apparent rate
      "D_star_z_local",         // central-tracer D_z over sigma^2 times the local shear rate
      // Q6 in the bottom, central and top third of a bounded gap
      "Q6_bottom", "Q6_centre", "Q6_top", "Q6_sqrtNb_bottom", "Q6_sqrtNb_centre",
      "Q6_sqrtNb_top",
      "S_kz_peak",  // the largest S(k_z) for 4 < k_z sigma < 10 (layering: Figs. 12-13)
      // Fig. 20 a: the non-shearable bed on the bottom wall (its top: where V_x reaches 10 % of
      // the wall speed difference), the flowing layers over it [sigma], Q6 sqrt(N_b) of each;
      // the largest layer V_x over the wall speed difference (< 0.1: nothing flows)
      "bed_thickness", "flowing_thickness", "Q6_sqrtNb_bed", "Q6_sqrtNb_flowing", "flow_speed_max",
      "mixing_profile_rms",  // light-fraction profiles against Eq. 25 at t* ~ 24, 33 (Fig. 10)
      "cluster_mean_size",   // DEM: mean size of contact clusters (>= 2 particles; Fig. 9)
      "cluster_kappa2",      // DEM: their mean chain-likeness kappa2 (size >= 3; Fig. 9)
  };
  return kNames;
}

ValidationCase parse_case(const std::string& toml_text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(toml_text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": "
      << e.description();
    throw CaseFileError(m.str());
  }
  ValidationCase c;
  c.path = path;
  c.file_text = toml_text;
  Section top(&root, "", path);
  const auto version = top.number("version");
  if (!version || *version != kCaseSchemaVersion)
    top.fail("version", "case files must start with version = " + std::to_string(kCaseSchemaVersion));
  c.name = top.string("name", fs::path(path).stem().string());
  if (c.name.empty() || c.name.find_first_of("/\\ ") != std::string::npos)
    top.fail("name", "must be non-empty without spaces or slashes");
  c.description = top.string("description", std::nullopt);
  c.figure = top.string("figure", std::string{});
  c.suite = top.string("suite", std::nullopt, {"quick", "full", "bounded"});
  c.known_disagreement = top.string("known_disagreement", std::string{});
  c.start_from = top.string("start_from", std::string{});
  if (c.start_from == c.name) top.fail("start_from", "a case cannot start from its own run");

  // ---- scene ----
  const bool has_file = top.has("scene_file"), has_inline = top.has("scene");
  if (has_file == has_inline) top.fail("scene_file", "give exactly one of scene_file or [scene]");
  Section set = top.sub("set");
  if (set.exists()) {
    flatten(*set.table(), "", c.scene.overrides);
    for (const auto& [k, v] : *set.table()) set.get(std::string(k.str()));
  }
  std::vector<io::Override> overrides(c.scene.overrides.begin(), c.scene.overrides.end());
  try {
    if (has_file) {
      fs::path f = top.string("scene_file", std::nullopt);
      if (f.is_relative()) f = fs::path(path).parent_path() / f;
      c.scene.file = fs::weakly_canonical(f).string();
      c.scene.resolved = io::load_scene(c.scene.file, overrides);
    } else {
      Section s = top.sub("scene");
      for (const auto& [k, v] : *s.table()) s.get(std::string(k.str()));
      std::ostringstream text;
      text << *s.table();
      c.scene.inline_toml = text.str();
      c.scene.resolved = io::parse_scene(c.scene.inline_toml, overrides, path + " [scene]");
    }
  } catch (const CaseFileError&) {
    throw;
  } catch (const std::exception& e) {
    throw CaseFileError(path + ": scene: " + e.what());
  }

  // ---- measure ----
  Section m = top.sub("measure");
  if (!m.exists()) top.fail("measure", "is required ([measure] observable = ...)");
  c.observable = m.string("observable", std::nullopt, observable_names());
  if (m.has("tau_window")) {
    if (c.observable != "free_time_alpha")
      m.fail("tau_window", "only applies to observable free_time_alpha");
    auto w = m.numbers("tau_window");
    if (w.size() != 2 || !(w[0] > 0.0) || !(w[1] > w[0]))
      m.fail("tau_window", "must be [lo, hi] with 0 < lo < hi (in mean free times)");
    c.measure_options["tau_window"] = w;
  } else if (c.observable == "free_time_alpha") {
    m.fail("tau_window", "is required for free_time_alpha (fit window in mean free times)");
  }
  m.finish();

  // ---- reference ----
  Section r = top.sub("reference");
  if (!r.exists()) top.fail("reference", "is required");
  c.reference = parse_reference(r, path);
  r.finish();

  // ---- tolerance ----
  Section t = top.sub("tolerance");
  if (!t.exists()) top.fail("tolerance", "is required");
  try {
    c.tolerance.kind = parse_tolerance_kind(t.string("kind", std::nullopt));
  } catch (const std::invalid_argument& e) {
    t.fail("kind", e.what());
  }
  c.tolerance.value = t.number("value").value_or(0.0);
  c.tolerance.sigma = t.number("sigma").value_or(0.0);
  c.tolerance.reason = t.string("reason", std::nullopt);
  t.finish();
  try {
    check_tolerance(c.tolerance);
  } catch (const std::invalid_argument& e) {
    t.fail("kind", e.what());
  }
  const bool is_range = std::holds_alternative<PublishedReference>(c.reference) &&
                        std::get<PublishedReference>(c.reference).low.has_value();
  if (is_range != (c.tolerance.kind == ToleranceKind::kRange))
    t.fail("kind", "tolerance kind \"range\" goes with (and only with) a published range");
  if (const auto* cr = std::get_if<CaseReference>(&c.reference); cr && cr->case_name == c.name)
    r.fail("case", "a case cannot reference itself");
  top.finish();
  return c;
}

ValidationCase load_case(const std::string& path) { return parse_case(read_text(path), path); }

std::vector<ValidationCase> load_cases(const std::string& dir) {
  if (!fs::is_directory(dir)) throw CaseFileError("case directory '" + dir + "' does not exist");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".toml") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  std::vector<ValidationCase> cases;
  std::set<std::string> names;
  for (const auto& f : files) {
    cases.push_back(load_case(f));
    if (!names.insert(cases.back().name).second)
      throw CaseFileError(f + ": duplicate case name '" + cases.back().name + "'");
  }
  return cases;
}

std::string describe(const Reference& reference) {
  std::ostringstream s;
  std::visit(
      [&](const auto& r) {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, TheoryReference>) {
          s << r.function << "(";
          bool first = true;
          for (const auto& [k, v] : r.args) {
            s << (first ? "" : ", ") << k << "=" << v;
            first = false;
          }
          s << ")";
        } else if constexpr (std::is_same_v<T, PublishedReference>) {
          if (r.value) {
            s << "published " << *r.value;
            if (r.error > 0.0) s << " +- " << r.error;
          } else {
            s << "published [" << *r.low << ", " << *r.high << "]";
          }
        } else if constexpr (std::is_same_v<T, CaseReference>) {
          s << "case " << r.case_name << (r.observable.empty() ? "" : ":" + r.observable);
        } else {
          s << "measured " << r.observable;
          if (r.factor != 1.0) s << " x " << r.factor;
        }
      },
      reference);
  return s.str();
}

}  // namespace granular::compare::validation
