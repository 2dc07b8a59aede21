/// Tier: unit. Semantics of the validation tolerances (compare/validation/tolerance.hpp) and of the
/// theory references that need no simulation (compare/validation/references.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "compare/validation/references.hpp"
#include "compare/validation/tolerance.hpp"
#include "sim/core/scene.hpp"
#include "theory/gaussian_closure.hpp"
#include "theory/radial_distribution.hpp"

namespace granular::compare::validation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Tolerance tol(ToleranceKind k, double value, double sigma = 0.0) { return {k, value, sigma, "test"}; }
ReferenceValue ref(double v, double e = 0.0) { return {v, e, std::nullopt, std::nullopt}; }

TEST(Tolerance, RelativeBoundIsInclusiveAndUsesTheReferenceMagnitude) {
  // Values are binary fractions, so the bound comparisons below are exact.
  const Tolerance t = tol(ToleranceKind::kRel, 0.25);
  EXPECT_TRUE(apply_tolerance(t, {1.25, 0.0}, ref(1.0)).pass);  // on the bound
  EXPECT_TRUE(apply_tolerance(t, {0.75, 0.0}, ref(1.0)).pass);
  EXPECT_FALSE(apply_tolerance(t, {1.2500001, 0.0}, ref(1.0)).pass);
  // Negative references (shear stress): the bound is 25% of |r|.
  EXPECT_TRUE(apply_tolerance(t, {-2.5, 0.0}, ref(-2.0)).pass);
  EXPECT_FALSE(apply_tolerance(t, {-2.6, 0.0}, ref(-2.0)).pass);
  const Verdict v = apply_tolerance(t, {1.125, 0.0}, ref(1.0));
  EXPECT_EQ(v.relative, 0.125);
  EXPECT_EQ(v.allowed, 0.25);
}

TEST(Tolerance, SigmaAllowanceAddsCombinedStandardErrors) {
  // s = hypot(0.375, 0.5) = 0.625 exactly; with k = 2 the bound is 0.25 + 1.25 = 1.5.
  const Tolerance t = tol(ToleranceKind::kRel, 0.25, 2.0);
  const Verdict v = apply_tolerance(t, {2.5, 0.375}, ref(1.0, 0.5));
  EXPECT_EQ(v.combined_error, 0.625);
  EXPECT_TRUE(v.pass);
  EXPECT_FALSE(apply_tolerance(t, {2.5001, 0.375}, ref(1.0, 0.5)).pass);
  // NaN errors count as zero.
  EXPECT_FALSE(apply_tolerance(t, {1.5, kNaN}, ref(1.0)).pass);
  EXPECT_TRUE(apply_tolerance(t, {1.25, kNaN}, ref(1.0)).pass);
}

TEST(Tolerance, AbsoluteAndSigmaKinds) {
  EXPECT_TRUE(apply_tolerance(tol(ToleranceKind::kAbs, 0.5), {2.5, 0.0}, ref(3.0)).pass);
  EXPECT_FALSE(apply_tolerance(tol(ToleranceKind::kAbs, 0.5), {2.49, 0.0}, ref(3.0)).pass);
  const Tolerance s3 = tol(ToleranceKind::kSigma, 3.0);
  EXPECT_TRUE(apply_tolerance(s3, {1.3, 0.1}, ref(1.0)).pass);
  EXPECT_FALSE(apply_tolerance(s3, {1.31, 0.1}, ref(1.0)).pass);
  // No error estimate: a sigma test cannot pass, even for equal values.
  EXPECT_FALSE(apply_tolerance(s3, {1.0, 0.0}, ref(1.0)).pass);
}

TEST(Tolerance, SignTestsAndTheirMargins) {
  const Tolerance above = tol(ToleranceKind::kAbove, 0.0);
  EXPECT_TRUE(apply_tolerance(above, {1.01, 0.0}, ref(1.0)).pass);
  EXPECT_FALSE(apply_tolerance(above, {1.0, 0.0}, ref(1.0)).pass);  // strict
  EXPECT_FALSE(apply_tolerance(above, {0.9, 0.0}, ref(1.0)).pass);
  // value = minimum relative excess.
  EXPECT_FALSE(apply_tolerance(tol(ToleranceKind::kAbove, 0.1), {1.05, 0.0}, ref(1.0)).pass);
  EXPECT_TRUE(apply_tolerance(tol(ToleranceKind::kAbove, 0.1), {1.11, 0.0}, ref(1.0)).pass);
  // sigma relaxes: 0.99 is within 1 s.e. (0.02) of 1.
  EXPECT_TRUE(apply_tolerance(tol(ToleranceKind::kAbove, 0.0, 1.0), {0.99, 0.02}, ref(1.0)).pass);
  const Tolerance below = tol(ToleranceKind::kBelow, 0.0);
  EXPECT_TRUE(apply_tolerance(below, {0.5, 0.0}, ref(1.0)).pass);
  EXPECT_FALSE(apply_tolerance(below, {1.5, 0.0}, ref(1.0)).pass);
  EXPECT_TRUE(apply_tolerance(below, {-1.5, 0.0}, ref(-1.0)).pass);
}

TEST(Tolerance, RangeUsesTheReferenceBounds) {
  const Tolerance t = tol(ToleranceKind::kRange, 0.0);
  const ReferenceValue r{0.0, 0.0, 1.0, 2.5};
  EXPECT_TRUE(apply_tolerance(t, {1.0, 0.0}, r).pass);
  EXPECT_TRUE(apply_tolerance(t, {2.5, 0.0}, r).pass);
  const Verdict out = apply_tolerance(t, {2.93, 0.05}, r);
  EXPECT_FALSE(out.pass);
  EXPECT_NEAR(out.deviation, 0.43, 1e-12);
  EXPECT_TRUE(apply_tolerance(tol(ToleranceKind::kRange, 0.0, 2.0), {2.55, 0.05}, r).pass);
  EXPECT_THROW(apply_tolerance(t, {1.0, 0.0}, ref(1.0)), std::invalid_argument);
  EXPECT_THROW(apply_tolerance(tol(ToleranceKind::kRel, 0.1), {1.0, 0.0}, r), std::invalid_argument);
}

TEST(Tolerance, NaNMeasurementNeverPasses) {
  for (auto k : {ToleranceKind::kRel, ToleranceKind::kAbs, ToleranceKind::kAbove, ToleranceKind::kBelow})
    EXPECT_FALSE(apply_tolerance(tol(k, 0.1, 1.0), {kNaN, 0.0}, ref(1.0)).pass);
  EXPECT_FALSE(apply_tolerance(tol(ToleranceKind::kRange, 0.0), {kNaN, 0.0}, ReferenceValue{0, 0, 0.0, 1.0}).pass);
}

TEST(Tolerance, InconsistentTolerancesAreRejected) {
  EXPECT_THROW(check_tolerance(tol(ToleranceKind::kRel, -0.1)), std::invalid_argument);
  EXPECT_THROW(check_tolerance(tol(ToleranceKind::kRel, 0.0)), std::invalid_argument);
  EXPECT_THROW(check_tolerance(tol(ToleranceKind::kSigma, 0.0)), std::invalid_argument);
  EXPECT_THROW(check_tolerance(tol(ToleranceKind::kSigma, 2.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(check_tolerance({ToleranceKind::kAbs, 0.1, 0.0, ""}), std::invalid_argument);
  EXPECT_NO_THROW(check_tolerance(tol(ToleranceKind::kAbove, 0.0)));
  EXPECT_THROW(parse_tolerance_kind("percent"), std::invalid_argument);
  EXPECT_EQ(parse_tolerance_kind("below"), ToleranceKind::kBelow);
  EXPECT_EQ(describe(tol(ToleranceKind::kRel, 0.05, 2.0)), "rel 0.05 +2s");
}

// ---- references -------------------------------------------------------------------------

TEST(EffectiveRestitution, MatchesTheClosedFormWhenTheShearShiftIsNegligible) {
  // Without the mean-shear shift and without clamping, with e(u) = 1 - a u^(1/5):
  //   1 - e_eff^2 = 2a (4T)^(1/10) Gamma(2.1) - a^2 (4T)^(1/5) Gamma(2.2)
  // (moments of u^3 exp(-u^2/(4T))). At T* = 1e4 the shift (|mu| <= 1/2) changes the result by
  // ~mu^2/(2 var) ~ 1e-5 relative; the quadrature is accurate to ~1e-9.
  const double e0 = 0.9, v0 = 1e6, t = 1e4;
  const double a = (1.0 - e0) / std::pow(v0, 0.2);
  const double loss = 2.0 * a * std::pow(4.0 * t, 0.1) * std::tgamma(2.1) -
                      a * a * std::pow(4.0 * t, 0.2) * std::tgamma(2.2);
  const double expected = std::sqrt(1.0 - loss);
  const double got = effective_restitution(e0, v0, t);
  EXPECT_NEAR((1.0 - got) / (1.0 - expected), 1.0, 1e-4);
}

TEST(EffectiveRestitution, LimitsAndMonotonicity) {
  EXPECT_EQ(effective_restitution(1.0, 50.0, 2.0), 1.0);
  // Hotter gas: faster impacts, lower e. Slower impacts than V0 on average: e_eff > e0.
  const double cold = effective_restitution(0.93, 52.08, 0.5);
  const double hot = effective_restitution(0.93, 52.08, 5.0);
  EXPECT_GT(cold, hot);
  EXPECT_GT(hot, 0.93);
  EXPECT_LT(cold, 1.0);
  EXPECT_THROW(effective_restitution(0.9, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(effective_restitution(0.9, 1.0, -1.0), std::invalid_argument);
}

core::Scene sheared(core::Restitution r, double phi) {
  core::Scene s;
  s.particles.count = 100;
  s.particles.diameter = 4.8e-3;
  s.particles.solid_fraction = phi;
  s.restitution = r;
  s.boundary = core::LeesEdwards{2.0};
  return s;
}

TEST(TheoryReference, ConstantRestitutionGivesTheGaussianClosureDirectly) {
  const core::Scene s = sheared(core::ConstantRestitution{0.9}, 0.3);
  const TheoryEvaluation ev =
      evaluate_theory({"T_star_gaussian_closure", {{"g0", "carnahan-starling"}}}, s, nullptr);
  theory::RadialDistribution cs;
  const double direct = theory::gaussian_closure_simple_shear(0.3, 0.9, cs).t_star;
  EXPECT_NEAR(ev.value.value / direct, 1.0, 1e-12);  // same call path, rounding only
  // THEORY.md 1.5 table, e = 0.9, phi = 0.3: T*_GME = 1.133 (4 digits printed).
  EXPECT_NEAR(ev.value.value, 1.133, 6e-4);
  EXPECT_EQ(ev.value.error, 0.0);
}

TEST(TheoryReference, ImpactVelocityLawIsSolvedSelfConsistently) {
  const core::Scene s = sheared(core::ImpactVelocityRestitution{0.93, 0.5}, 0.3);
  const RestitutionLaw law = restitution_law(s);
  EXPECT_TRUE(law.velocity_dependent);
  EXPECT_NEAR(law.v0_star, 0.5 / (4.8e-3 * 2.0), 1e-12);
  const ShearPrediction p = predict_shear("gaussian_closure", 0.3, law, "carnahan-starling", kNaN);
  // Fixed point: the e used is the effective e at the predicted temperature, to the iteration
  // tolerance (1e-10 relative in T*, times |de/dlnT| ~ 0.01).
  EXPECT_NEAR(p.e_used, effective_restitution(0.93, law.v0_star, p.t_star), 1e-9);
  EXPECT_GT(p.e_used, 0.93);
  // With e = e0 the prediction is the constant-e one, and colder.
  const ShearPrediction p0 = predict_shear("gaussian_closure", 0.3, law, "carnahan-starling", kNaN, true);
  EXPECT_EQ(p0.e_used, 0.93);
  EXPECT_LT(p0.t_star, p.t_star);
}

TEST(TheoryReference, MeasuredArgumentsAndUnknownNames) {
  const core::Scene s = sheared(core::ConstantRestitution{0.9}, 0.2);
  const MeasuredLookup lookup = [](const std::string& name) -> std::optional<Measured> {
    if (name == "T_star") return Measured{2.0, 0.02};
    if (name == "T_star_zz") return Measured{1.8, 0.018};
    return std::nullopt;
  };
  // D*_z (seed form) = sqrt(pi) sqrt(T_z*)/(8 (1+e) phi g0), here with CS g0.
  const TheoryEvaluation d = evaluate_theory(
      {"D_star_z_seed", {{"g0", "carnahan-starling"}, {"temperature", "measured"}}}, s, lookup);
  const double g0 = theory::g0(theory::RadialDistribution{}, 0.2);
  EXPECT_NEAR(d.value.value, std::sqrt(std::numbers::pi * 1.8) / (8.0 * 1.9 * 0.2 * g0), 1e-12);
  EXPECT_NEAR(d.value.error / d.value.value, 0.005, 1e-12);  // half the relative error of T_z*
  EXPECT_THROW(evaluate_theory({"no_such_function", {}}, s, lookup), std::invalid_argument);
  EXPECT_THROW(evaluate_theory({"T_star_lsjc", {{"gzero", "seed"}}}, s, lookup), std::invalid_argument);
  EXPECT_THROW(evaluate_theory({"mean_free_time_enskog", {{"temperature", "measured"}}}, s, nullptr),
               std::runtime_error);
  // E[chi_13]/sqrt(13) for random bonds.
  const TheoryEvaluation q = evaluate_theory({"Q6_sqrtNb_uncorrelated", {}}, s, nullptr);
  EXPECT_NEAR(q.value.value, 0.98097, 1e-5);
  EXPECT_EQ(evaluate_theory({"half_vorticity", {}}, s, nullptr).value.value, 0.5);
}

}  // namespace
}  // namespace granular::compare::validation
