// Tier T1 (regression, ~5 s): the validation analysis of a run between walls (compare/
// validation/run_analysis): the centre-density profile holds every grain, S(k_z), Q6 per third
// of the gap, the central-tracer D_z and the bed / flowing-layer measures are measured; an unbounded run has none of the
// wall-only observables; the wall-stress signal of the report agrees with the summary's. The
// start is the random dense packing.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "compare/run_driver.hpp"
#include "compare/validation/run_analysis.hpp"
#include "sim/core/constants.hpp"
#include "tests/support/scene_builders.hpp"

namespace granular::compare::validation {
namespace {

using json = nlohmann::json;

core::Scene sheared_between_walls(double phi) {
  core::Scene s = test::periodic_gas(1500, phi, 0.9, 11);
  core::Walls w;
  w.diameter = w.spacing = 1e-3;
  w.jitter_xy = w.jitter_z = 0.2e-3;
  w.top_velocity = 0.02;  // 20 sigma/s over a gap of ~16 sigma: gamma_dot ~ 2.5 1/s
  w.bottom_velocity = -0.02;
  w.gap = 16e-3;
  s.boundary = w;
  s.initial.placement = core::Placement::kRandomDense;
  s.initial.velocity = core::VelocityInit::kPaperShear;
  const double tu = 1.0 / s.shear_rate();
  s.run.equilibration = 5.0 * tu;
  s.run.duration = 20.0 * tu;
  s.output.sample_interval = 0.25 * tu;
  core::validate(s);
  return s;
}

json analyse(const core::Scene& s) {
  RunAnalysis analysis(s);
  RunOptions o;
  o.quiet = true;
  o.observers = analysis.observers();
  const RunResult r = run_scene(s, o);
  return analysis.record(r.summary_json);
}

double value(const json& rec, const std::string& name) {
  const json& v = rec.at("measurements").at(name).at("value");
  return v.is_number() ? v.get<double>() : NAN;
}

TEST(BoundedAnalysis, CentreDensityHoldsEveryGrainAndTheWallObservablesAreMeasured) {
  const core::Scene s = sheared_between_walls(0.45);
  const json rec = analyse(s);
  const json& c = rec.at("arrays").at("centre_density");
  const auto phi = c.at("centre_solid_fraction").get<std::vector<double>>();
  const auto z = c.at("z").get<std::vector<double>>();
  ASSERT_GT(c.at("samples").get<int>(), 10);
  const json& box = rec.at("scene_info").at("box");
  const double area = box[0].get<double>() * box[1].get<double>();
  const double dz = z[1] - z[0];
  double grains = 0.0;
  for (double p : phi) grains += p * area * dz * 6.0 / core::kPi;
  EXPECT_NEAR(grains, 1500.0, 1e-9 * 1500.0);  // every centre lies in the gap at every sample
  // No grain centre closer to a backstop than sigma/2 (the bins there stay empty).
  for (std::size_t b = 0; b < z.size(); ++b) {
    if (std::abs(z[b]) > 0.5 * c.at("lz").get<double>() - 0.45) {
      EXPECT_EQ(phi[b], 0.0) << z[b];
    }
  }
  for (const char* k : {"S_kz_peak", "Q6_bottom", "Q6_centre", "Q6_top", "Q6_sqrtNb_centre",
                        "D_star_z", "local_shear_rate_star", "D_star_z_local", "mixing_profile_rms"})
    EXPECT_TRUE(std::isfinite(value(rec, k))) << k;
  EXPECT_NE(rec["measurements"]["D_star_z"]["note"].get<std::string>().find("central tracers"),
            std::string::npos);
  // A fluid at phi = 0.45: Q6 of each third far below a crystal's (FCC 0.5745).
  for (const char* k : {"Q6_bottom", "Q6_centre", "Q6_top"}) EXPECT_LT(value(rec, k), 0.2) << k;
  // Fig. 20's measures in a fluid sheared by both walls: the flow starts at the bottom wall
  // (10 % of the speed difference within the first layer, about 1.3 sigma from the plane), the
  // flowing layers fill the rest of the gap to the top wall particles' lower surface, and their
  // bonds are disordered (Q6 sqrt(N_b) of order 1, against 50 or more for the layered gaps of
  // Figs. 12-14); the top layer nearly follows its wall (Fig. 10: about 0.9).
  const double lz = box[2].get<double>();
  EXPECT_LT(value(rec, "bed_thickness"), 1.5);
  EXPECT_GT(value(rec, "bed_thickness"), 0.0);
  EXPECT_NEAR(value(rec, "bed_thickness") + value(rec, "flowing_thickness"), lz - 0.5, 1e-9);
  EXPECT_LT(value(rec, "Q6_sqrtNb_flowing"), 10.0);
  EXPECT_GT(value(rec, "flow_speed_max"), 0.7);
  EXPECT_LT(value(rec, "flow_speed_max"), 1.0);

  // The report's P*(t) runs from t = 0; over production its mean is the summary's wall stress
  // (the same collisions in the same bins: 80 bins of 0.25 from t* = 5, 20 blocks of 4).
  const json& w = rec.at("arrays").at("wall_signal");
  const auto t = w.at("t").get<std::vector<double>>();
  ASSERT_EQ(t.size(), 100u);
  EXPECT_NEAR(t.front(), 0.125, 1e-12);
  for (const char* side : {"bottom", "top"}) {
    const auto p = w.at(std::string("P_zz_") + side).get<std::vector<double>>();
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] > w.at("production_start").get<double>()) {
        sum += p[k];
        ++n;
      }
    const double summary = rec.at("summary").at("walls").at(side).at("P_zz_star").get<double>();
    EXPECT_NEAR(sum / static_cast<double>(n), summary, 1e-9 * summary) << side;
  }
  // The PDF and the Morlet map of the top wall's P*_zz cover the same production bins: the
  // Gaussian fit's mean is the summary's mean stress.
  const json& pdf = rec.at("arrays").at("wall_stress_pdf");
  EXPECT_EQ(pdf.at("samples").get<int>(), 80);
  const double top = rec.at("summary").at("walls").at("top").at("P_zz_star").get<double>();
  EXPECT_NEAR(pdf.at("gaussian").at("mu").get<double>(), top, 1e-9 * top);
  const json& cwt = rec.at("arrays").at("wall_stress_cwt");
  EXPECT_EQ(cwt.at("periods").size(), 48u);
  EXPECT_EQ(cwt.at("modulus").size(), 48u);
  EXPECT_EQ(cwt.at("modulus")[0].size(), cwt.at("times").size());
  EXPECT_NEAR(cwt.at("times")[0].get<double>(), 5.125, 1e-12);  // the first production bin
  // The projection holds every grain, inside the gap.
  const auto pz = rec.at("arrays").at("yz_projection").at("z").get<std::vector<double>>();
  ASSERT_EQ(pz.size(), 1500u);
  for (double z : pz) EXPECT_LT(std::abs(z), 0.5 * c.at("lz").get<double>());
}

TEST(BoundedAnalysis, UnboundedRunHasNoWallObservables) {
  core::Scene s = test::sheared_gas(500, 0.3, 3);
  s.run.duration = 10.0 / s.shear_rate();
  s.output.sample_interval = 0.5 / s.shear_rate();
  core::validate(s);
  const json rec = analyse(s);
  EXPECT_FALSE(rec.at("arrays").contains("centre_density"));
  EXPECT_FALSE(rec.at("arrays").contains("wall_signal"));
  EXPECT_TRUE(std::isfinite(value(rec, "S_kz_peak")));
  for (const char* k : {"Q6_centre", "D_star_z_local", "wall_slip_star", "mixing_profile_rms",
                        "bed_thickness", "flowing_thickness", "Q6_sqrtNb_flowing", "flow_speed_max"})
    EXPECT_TRUE(std::isnan(value(rec, k))) << k;
}

}  // namespace
}  // namespace granular::compare::validation
