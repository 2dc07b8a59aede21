#include "compare/validation/report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "compare/validation/references.hpp"
#include "sim/dem/binary_collision.hpp"
#include "sim/io/atomic_file.hpp"
#include "theory/radial_distribution.hpp"
#include "compare/validation/json_number.hpp"

namespace granular::compare::validation {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();


std::string law_key(const RestitutionLaw& l) {
  char buf[96];
  if (l.velocity_dependent)
    std::snprintf(buf, sizeof buf, "impact_velocity e0=%g V0*=%.4g", l.e0, l.v0_star);
  else
    std::snprintf(buf, sizeof buf, "constant e=%g", l.e0);
  return buf;
}

std::string f(double x, int prec = 4) {
  if (!std::isfinite(x)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", prec, x);
  return buf;
}

template <class F>
double safe(F&& fn) {
  try {
    return fn();
  } catch (const std::exception&) {
    return kNaN;
  }
}

}  // namespace

std::string theory_curves_json(const std::vector<const ValidationCase*>& cases) {
  std::map<std::string, RestitutionLaw> laws;
  for (const auto* c : cases) {
    if (!(c->scene.resolved.shear_rate() > 0.0)) continue;
    const RestitutionLaw l = restitution_law(c->scene.resolved);
    laws[law_key(l)] = l;
  }
  json out = json::object();
  out["note"] =
      "Reduced units (sigma, 1/gamma_dot); paper axes (z gradient). T_*: steady unbounded simple "
      "shear of smooth spheres; *_eff: self-consistent effective restitution of the e(V) law "
      "(compare/validation/references.hpp); *_e0: e = e0 as in the paper's Eq. 15 curves; g_c: "
      "the paper's g0 with phi_m = 0.65; cs: Carnahan-Starling.";
  json curves = json::object();
  for (const auto& [key, law] : laws) {
    json c = json::object();
    std::vector<double> phi;
    for (int k = 10; k <= 59; ++k) phi.push_back(0.01 * k);
    std::vector<json> cols(12, json::array());
    for (double p : phi) {
      const double nan = kNaN;
      double t_lsjc_e0 = safe([&] { return predict_shear("lsjc", p, law, "seed", nan, true).t_star; });
      double t_lsjc = safe([&] { return predict_shear("lsjc", p, law, "seed", nan).t_star; });
      double t_gd99 = safe([&] { return predict_shear("gd99", p, law, "seed", nan).t_star; });
      ShearPrediction gc_cs;
      gc_cs.t_star = gc_cs.t_gradient = gc_cs.e_used = kNaN;
      try {
        gc_cs = predict_shear("gaussian_closure", p, law, "carnahan-starling", nan);
      } catch (const std::exception&) {
      }
      double t_gc_gc = safe([&] { return predict_shear("gaussian_closure", p, law, "seed", nan).t_star; });
      const double sqrt_pi = std::sqrt(std::acos(-1.0));
      const double e = gc_cs.e_used;
      const double g_c = safe([&] {
        theory::RadialDistribution r;
        r.model = theory::G0Model::seed;
        return theory::g0(r, p);
      });
      const double g_cs = safe([&] { return theory::g0(theory::RadialDistribution{}, p); });
      const double d_seed = sqrt_pi * std::sqrt(gc_cs.t_gradient) / (8.0 * (1.0 + e) * p * g_c);
      const double d_grad = sqrt_pi * gc_cs.t_gradient / (8.0 * (1.0 + e) * p * g_cs * std::sqrt(gc_cs.t_star));
      const double mft_cs = 1.0 / (24.0 / sqrt_pi * p * g_cs * std::sqrt(gc_cs.t_star));
      const double mft_gc = 1.0 / (24.0 / sqrt_pi * p * g_c * std::sqrt(gc_cs.t_star));
      const double vals[12] = {t_lsjc_e0, t_lsjc, t_gd99, gc_cs.t_star, t_gc_gc, gc_cs.t_gradient,
                               e, d_seed, d_grad, mft_cs, mft_gc, p};
      for (int i = 0; i < 12; ++i) cols[static_cast<std::size_t>(i)].push_back(num(vals[i]));
    }
    static const char* kNames[12] = {"T_lsjc_gc_e0", "T_lsjc_gc_eff", "T_gd99_gc_eff", "T_gauss_cs_eff",
                                     "T_gauss_gc_eff", "Tz_gauss_cs_eff", "e_eff", "Dz_seed_gc_gauss",
                                     "Dz_grad_cs_gauss", "mft_enskog_cs_gauss", "mft_enskog_gc_gauss",
                                     "phi"};
    for (int i = 0; i < 12; ++i) c[kNames[i]] = cols[static_cast<std::size_t>(i)];
    c["velocity_dependent"] = law.velocity_dependent;
    c["e0"] = law.e0;
    c["V0_star"] = law.v0_star;
    curves[key] = c;
  }
  out["curves"] = curves;
  return out.dump(1);
}

std::string contact_curves_json() {
  // Fig. 8: a binary collision of two 4.8 mm glass beads at 0.56 m/s with the paper's linear
  // (Kelvin, k_n = 6e4 kg/s^2, gamma_n = 3162 1/s) and nonlinear (Hertz, K_n = 2.24e9 Pa m^0.5,
  // G_n(V)) laws, the defaults of core::DemParams; Dormand-Prince at t_c/1000.
  json out = json::object();
  out["note"] = "F(t) of a binary collision, 4.8 mm glass beads, V_n = 0.56 m/s (SI)";
  for (const char* law : {"linear", "hertz"}) {
    dem::BinaryCollisionSetup s;
    s.params.normal_model = law;
    s.params.integrator = "dopri5";
    s.params.rtol = 0.0;
    s.params.dt_fraction_of_tc = 1000.0;
    s.normal_speed = 0.56;
    const dem::BinaryCollisionResult r = dem::simulate_binary_collision(s);
    std::vector<double> t, f;
    for (const auto& c : r.curve) {
      t.push_back(c.t);
      f.push_back(c.fn);
    }
    out[law] = {{"t", t},
                {"fn", f},
                {"contact_time", num(r.contact_time)},
                {"peak_force", num(r.peak_force)},
                {"restitution", num(r.restitution)}};
  }
  return out.dump();
}

std::string write_report(const SuiteResult& result, const ReportOptions& opt, std::ostream& log) {
  const fs::path out(opt.out_dir);
  fs::create_directories(out);
  // Cases of this invocation (for the curves and the figure script).
  const std::vector<ValidationCase> all = load_cases(opt.case_dir);
  std::vector<std::string> names;
  for (const auto& c : result.cases) names.push_back(c.name);
  const std::vector<const ValidationCase*> selected = select_cases(all, "all", names);
  {
    io::write_text_file_atomically((out / "theory_curves.json").string(),
                                   theory_curves_json(selected) + "\n");
    io::write_text_file_atomically((out / "contact_curves.json").string(), contact_curves_json() + "\n");
    json list = json::array();
    for (const auto& c : result.cases) list.push_back({{"name", c.name}, {"run", c.run}});
    io::write_text_file_atomically((out / "report_cases.json").string(), list.dump(1) + "\n");
  }
  std::string figure_log;
  if (!opt.figure_script.empty()) {
    const std::string cmd = opt.python + " '" + opt.figure_script + "' '" + out.string() + "' 2>&1";
    log << "[validate] figures: " << cmd << "\n" << std::flush;
    if (FILE* p = popen(cmd.c_str(), "r")) {
      char buf[512];
      while (fgets(buf, sizeof buf, p)) figure_log += buf;
      const int rc = pclose(p);
      if (rc != 0) log << "[validate] warning: figure script failed (exit " << rc << "):\n" << figure_log;
    } else {
      log << "[validate] warning: cannot start " << opt.python << "\n";
    }
  }

  int pass = 0, fail = 0, error = 0, known = 0;
  for (const auto& c : result.cases) {
    if (c.status == "PASS" || c.status == "XPASS") {
      ++pass;
    } else if (c.status == "KNOWN") {
      ++known;
    } else if (c.status == "FAIL") {
      ++fail;
    } else {
      ++error;
    }
  }
  std::ostringstream md;
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  const bool bounded_suite =
      !selected.empty() && std::all_of(selected.begin(), selected.end(), [](const ValidationCase* c) {
        return c->suite == "bounded";
      });
  const bool with_dem = std::any_of(selected.begin(), selected.end(), [](const ValidationCase* c) {
    return c->scene.resolved.engine == core::EngineKind::kDem;
  });
  md << "# Validation report: " << opt.suite << "\n\n"
     << (bounded_suite ? "Reproduction of Sec. IV A of " : "Reproduction of Sec. III of ")
     << "Zamankhan et al., \"Fine structures in sheared granular flows\", PRE 66, 021303 (2002): "
     << (bounded_suite ? "shear between two rough walls of wall particles"
                       : "unbounded simple shear (Lees-Edwards)")
     << (with_dem ? ", event-driven hard spheres and the soft-sphere DEM.\n\n"
                  : ", event-driven hard spheres.\n\n")
     << "- generated: " << date << ", code version `" << opt.code_version << "`\n"
     << "- command: `" << opt.command_line << "`\n"
     << "- result: **" << pass << " PASS, " << known << " KNOWN (documented disagreements), " << fail
     << " FAIL, " << error << " ERROR** of "
     << result.cases.size() << " cases; " << result.runs_total << " runs (" << result.runs_executed
     << " simulated now, the rest cached); wall time " << f(result.wall_s, 3) << " s"
     << (result.interrupted ? " (**interrupted**)" : "") << "\n\n"
     << "Units: T* = T/(sigma gamma_dot)^2 with T = <C^2>/3 (per component for T_xx, T_yy, T_zz), "
        "D* = D/(sigma^2 gamma_dot), t* = gamma_dot t, P* = P/(rho_p sigma^2 gamma_dot^2). Axes as "
        "in the paper: x flow, y vorticity, z gradient. Tolerance semantics: "
        "compare/VALIDATION.md.\n\n"
     << "## Results\n\n"
     << format_table(result, true) << "\n";

  // ---- disagreements with the paper ----
  md << "## Where the toolkit and the paper differ\n\n"
     << "Differences are (measured - paper)/paper. \"Paper\" means a number printed in the paper "
        "(published references) or the paper's own theory curve (LSJC-type Eq. 15 with g_c and "
        "e = e0, i.e. `restitution=e0`).\n\n";
  std::map<std::string, const ValidationCase*> by_name;
  for (const auto* c : selected) by_name[c->name] = c;
  int listed = 0;
  for (const auto& r : result.cases) {
    const ValidationCase* c = by_name.count(r.name) ? by_name[r.name] : nullptr;
    if (!c) continue;
    bool paper = std::holds_alternative<PublishedReference>(c->reference);
    if (const auto* t = std::get_if<TheoryReference>(&c->reference))
      paper = t->args.count("restitution") && t->args.at("restitution") == "e0";
    if (!paper) continue;
    ++listed;
    md << "- **" << r.name << "** (" << r.observable << "): measured " << f(r.measured.value) << " +- "
       << f(r.measured.error, 2) << " vs paper ";
    if (r.reference.low && r.reference.high) {
      md << "range [" << f(*r.reference.low) << ", " << f(*r.reference.high) << "]";
      md << (!std::isfinite(r.measured.value) ? ": no measured value"
             : r.verdict.deviation == 0.0  ? ": inside"
                                           : ": outside by " + f(r.verdict.deviation, 3));
    } else {
      md << f(r.reference.value);
      if (std::isfinite(r.verdict.relative)) md << ": difference " << (r.verdict.relative >= 0 ? "+" : "")
                                                << f(100.0 * r.verdict.relative, 3) << "%";
    }
    md << " -> " << r.status << " under `" << r.tolerance_text << "`. Source: " << r.reference_note << "\n";
  }
  if (listed == 0) md << "(no case of this suite compares with a number of the paper)\n";

  // T* against the paper's own theory curve, for every T* case of a smooth sheared scene.
  // The section is left out when no case has such a row (a DEM-only or bounded selection).
  std::ostringstream rows;
  const auto intro = "\nT* against the paper's kinetic-theory curve (Eq. 15 taken as LSJC with the paper's g_c, "
        "phi_m = 0.65, and e = e0; THEORY.md 1.2.1). The paper reports simulations above this curve "
        "at high phi; for the e(Vn) law the toolkit is above it at every phi, because the effective "
        "restitution of the collisions is well above e0 (the effective e is listed):\n\n"
      "| case | phi | measured T* | paper's curve | difference | e_eff of the e(Vn) law |\n|---|---|---|---|---|---|\n";
  for (const auto& r : result.cases) {
    const ValidationCase* c = by_name.count(r.name) ? by_name[r.name] : nullptr;
    if (!c || r.observable != "T_star" || !std::isfinite(r.measured.value)) continue;
    if (!std::holds_alternative<core::Smooth>(c->scene.resolved.tangential)) continue;
    if (std::holds_alternative<CaseReference>(c->reference)) continue;
    const double phi = c->scene.resolved.particles.solid_fraction;
    try {
      const RestitutionLaw law = restitution_law(c->scene.resolved);
      const double paper = predict_shear("lsjc", phi, law, "seed", kNaN, true).t_star;
      const double e_eff = theory_restitution(law, r.measured.value);
      rows << "| " << r.name << " | " << phi << " | " << f(r.measured.value) << " | " << f(paper) << " | "
         << (r.measured.value >= paper ? "+" : "") << f(100.0 * (r.measured.value / paper - 1.0), 3) << "% | "
         << (law.velocity_dependent ? f(e_eff, 4) : "constant e = " + f(law.e0)) << " |\n";
    } catch (const std::exception& e) {
      rows << "| " << r.name << " | " << phi << " | " << f(r.measured.value) << " | error: " << e.what() << " | | |\n";
    }
  }
  if (!rows.str().empty()) md << intro << rows.str();

  // Ratios claimed by the paper (case references: smooth/rough, e(Vn)/constant e).
  bool header = false;
  for (const auto& r : result.cases) {
    const ValidationCase* c = by_name.count(r.name) ? by_name[r.name] : nullptr;
    if (!c || !std::holds_alternative<CaseReference>(c->reference)) continue;
    if (!header) {
      md << "\nRatios between runs (paper: T*_smooth/T*_rough up to 3 at phi ~ 0.4; constant e = 0.93 "
            "'slightly lower' than e(Vn)):\n\n";
      header = true;
    }
    md << "- " << r.name << ": " << r.reference_note << " / measured = "
       << f(r.reference.value / r.measured.value, 3) << " (" << r.status << ")\n";
  }
  md << "\nCases that FAIL or ERROR against theory are listed in the table above; their notes are in "
        "the case details below.\n\n";

  // ---- figures ----
  md << "## Figures\n\n";
  static const std::pair<const char*, const char*> kFigures[] = {
      {"fig2b_temperature.png", "Fig. 2b: T* against phi, simulations over kinetic-theory curves"},
      {"fig2c_profiles_smooth.png", "Fig. 2c: temperature profiles, smooth spheres"},
      {"fig2d_velocity_pdf.png", "Fig. 2d: peculiar-velocity PDFs as ln(-ln p/p0) against ln|v|"},
      {"fig2e_profiles_rough.png", "Fig. 2e: temperature profiles, rough spheres"},
      {"fig2f_spin_pdf.png", "Fig. 2f: spin PDFs, rough spheres"},
      {"fig3_q6.png", "Fig. 3: Q6 sqrt(N_b) against phi"},
      {"fig4_mixing.png", "Fig. 4: light-particle fraction profiles against the Fickian series"},
      {"fig5b_msd.png", "Fig. 5b / 6a: mean-square displacement along z"},
      {"fig5c_diffusion.png", "Fig. 5c / 6b: D_z* against phi over kinetic theory"},
      {"fig7_free_times.png", "Fig. 7: free-time PDFs and mean free time against phi"},
      {"fig08_contact_force.png",
       "Fig. 8: binary-collision force against time, linear and nonlinear contact laws"},
      {"fig09_clusters.png", "Fig. 9: contact-cluster size PDFs and chain-likeness (DEM runs)"},
      {"fig10_bounded_profiles.png", "Figs. 10-12: layer profiles across the gap between rough walls"},
      {"fig10c_light_profiles.png", "Fig. 10 c: light-particle fraction against the drift-diffusion Eq. 25"},
      {"fig12_bounded_structure.png",
       "Figs. 10-13: layering between the walls (centre density, S(k_z)) and Q6 sqrt(N_b)(t)"},
      {"fig12_yz_projections.png", "Figs. 12 and 14: yz projections of the final states"},
      {"fig14_wall_stress.png", "Figs. 10 a and 14: wall stress P*(t) of both walls from the start"},
      {"fig18_wall_stress_pdf.png", "Figs. 16-18: PDF of the top wall's P*_zz with Gaussian and exponential fits"},
      {"fig19_wall_stress_cwt.png", "Fig. 19: Morlet wavelet modulus of the top wall's P*_zz"},
      {"fig20_gravity_bed.png",
       "Fig. 20 a, b: the ordered bed under gravity and the layers flowing over it"},
      {"fig20_stick_slip.png",
       "Fig. 20: stick-slip of the loaded, spring-driven top wall (slips shaded)"},
  };
  int figs = 0;
  for (const auto& [file, caption] : kFigures) {
    if (!fs::exists(out / file)) continue;
    md << "### " << caption << "\n\n![" << caption << "](" << file << ")\n\n";
    ++figs;
  }
  if (figs == 0) md << "(no figures: " << (opt.figure_script.empty() ? "disabled" : "the figure script produced none") << ")\n\n";
  if (!figure_log.empty()) md << "Figure script output:\n\n```\n" << figure_log << "```\n\n";

  // ---- case details ----
  md << "## Case details\n\n";
  for (const auto& r : result.cases) {
    const ValidationCase* c = by_name.count(r.name) ? by_name[r.name] : nullptr;
    md << "### " << r.name << " — " << r.status << "\n\n";
    if (c) md << c->description << "\n\n";
    md << "- observable: `" << r.observable << "` = " << f(r.measured.value) << " +- " << f(r.measured.error, 2);
    if (!r.note.empty()) md << " (" << r.note << ")";
    md << "\n- reference: " << r.reference_text << " = ";
    if (r.reference.low && r.reference.high)
      md << "[" << f(*r.reference.low) << ", " << f(*r.reference.high) << "]";
    else
      md << f(r.reference.value);
    if (!r.reference_note.empty()) md << " (" << r.reference_note << ")";
    md << "\n- tolerance: `" << r.tolerance_text << "` — " << r.tolerance_reason << "\n";
    if (c) md << "- scene: " << (c->scene.file.empty() ? "inline" : fs::path(c->scene.file).filename().string())
              << ", run `" << r.run << "` (" << f(r.run_wall_s, 3) << " s)\n";
    md << "\n";
  }
  const fs::path path = out / "report.md";
  io::write_text_file_atomically(path.string(), md.str());
  return path.string();
}

}  // namespace granular::compare::validation
