// Validation: the CVODE method-of-lines solution of the drift-diffusion equation (seed Eq. 25)
// against the Fickian series (pure-diffusion limit) and analytic steady states with drift.
#include "theory/drift_diffusion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "theory/mixing_series.hpp"

namespace granular::theory {
namespace {

const double kPi = std::numbers::pi;
constexpr double kLength = 30.0;  // L_z = 30 sigma (seed's bounded runs), sigma* = 1/30

DriftDiffusionProblem fickian(DriftDiffusionBoundary boundary, double d) {
  DriftDiffusionProblem p;
  p.z_min = -0.5 * kLength;
  p.z_max = 0.5 * kLength;
  p.cells = 200;
  p.boundary = boundary;
  p.profiles.temperature = [](double) { return 1.3; };
  p.profiles.diffusion = [d](double) { return d; };
  p.initial_density = [](double z) { return z > 0.0 ? 1.0 : 0.0; };
  p.relative_tolerance = 1e-9;
  p.absolute_tolerance = 1e-13;
  return p;
}

double max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(DriftDiffusion, PureFickianLimitMatchesTheSeries) {
  // D* = 0.5 uniform, no drift, step initial condition (interface on a cell face). Tolerance 5e-5:
  // the scheme is second order (h = 0.15 sigma; error ~h^2 rho''/24 ~ 1e-5 for a profile of width
  // sqrt(4 D t) >= 8.5 sigma) and cell averages are compared with point values of the series
  // (another ~1e-5); CVODE rtol 1e-9 adds ~1e-9. Measured maximum 3.0e-5 at t* = 36.
  const double d = 0.5;
  const double sigma_star = 1.0 / kLength;
  for (auto [boundary, geometry] :
       {std::pair{DriftDiffusionBoundary::no_flux_walls, MixingGeometry::no_flux_walls},
        std::pair{DriftDiffusionBoundary::periodic, MixingGeometry::periodic}}) {
    auto p = fickian(boundary, d);
    p.output_times = {36.0, 150.0, 600.0};
    const auto s = solve_drift_diffusion(p);
    for (std::size_t k = 0; k < s.times.size(); ++k) {
      std::vector<double> series(s.z.size());
      for (std::size_t i = 0; i < s.z.size(); ++i) {
        series[i] =
            fickian_mixing_fraction(geometry, s.z[i] / kLength, s.times[k], d, sigma_star).value;
      }
      EXPECT_LT(max_abs_difference(s.density[k], series), 5e-5) << "t* = " << s.times[k];
      // Conservative scheme: the amount is conserved to round-off.
      EXPECT_NEAR(s.amount[k], 0.5 * kLength, 1e-10);
    }
  }
}

TEST(DriftDiffusion, SecondOrderConvergence) {
  // Halving h reduces the error against the series by ~4 (ratio between 3 and 5).
  const double d = 0.5;
  double error[2];
  int k = 0;
  for (int cells : {50, 100}) {
    auto p = fickian(DriftDiffusionBoundary::no_flux_walls, d);
    p.cells = cells;
    p.initial_density = [](double z) { return 0.5 + 0.5 * std::sin(kPi * z / kLength); };
    p.output_times = {100.0};
    const auto s = solve_drift_diffusion(p);
    // Exact: the single mode decays; compare cell averages with exact cell averages.
    const double decay = std::exp(-kPi * kPi * d * 100.0 / (kLength * kLength));
    const double h = kLength / cells;
    double e = 0.0;
    for (std::size_t i = 0; i < s.z.size(); ++i) {
      const double average = 0.5 + 0.5 * decay * std::sin(kPi * s.z[i] / kLength) *
                                       std::sin(kPi * h / (2 * kLength)) /
                                       (kPi * h / (2 * kLength));
      e = std::max(e, std::abs(s.density[0][i] - average));
    }
    error[k++] = e;
  }
  EXPECT_GT(error[0] / error[1], 3.0);
  EXPECT_LT(error[0] / error[1], 5.0);
}

TEST(DriftDiffusion, SteadyStateWithStressDrift) {
  // D* = 0.5, B* = 0.4, U*(z) = 0.3 cos(pi z/L), uniform T*: zero flux gives
  // rho ∝ 1/(D* + B* U*(z)). Run to t* = 4000 (slowest relaxation time L^2/(pi^2 D) = 182):
  // the transient is e^-22 ~ 3e-10. Tolerances: 1e-6 relative against the exact steady state of the
  // discrete scheme (time-integration error; measured 3e-12), 2e-5 against the continuum formula
  // (O(h^2) = (0.15/30)^2 pi^2 x O(1) ~ 1e-5 of the profile variation; measured 1.8e-6).
  DriftDiffusionProblem p = fickian(DriftDiffusionBoundary::no_flux_walls, 0.5);
  p.profiles.mobility = [](double) { return 0.4; };
  p.profiles.potential = [](double z) { return 0.3 * std::cos(kPi * z / kLength); };
  p.initial_density = [](double) { return 1.0; };
  p.output_times = {4000.0};
  const auto s = solve_drift_diffusion(p);
  const auto discrete = drift_diffusion_discrete_steady_state(p, kLength);
  std::vector<double> analytic(s.z.size());
  double norm = 0.0;
  // Normalise the continuum solution with a fine midpoint rule (error ~1e-9).
  const int fine = 20000;
  for (int i = 0; i < fine; ++i) {
    const double z = -0.5 * kLength + (i + 0.5) * kLength / fine;
    norm += 1.0 / (0.5 + 0.4 * 0.3 * std::cos(kPi * z / kLength)) * kLength / fine;
  }
  for (std::size_t i = 0; i < s.z.size(); ++i) {
    analytic[i] = kLength / norm / (0.5 + 0.4 * 0.3 * std::cos(kPi * s.z[i] / kLength));
  }
  for (std::size_t i = 0; i < s.z.size(); ++i) {
    EXPECT_NEAR(s.density[0][i] / discrete[i], 1.0, 1e-6) << "z = " << s.z[i];
    EXPECT_NEAR(s.density[0][i] / analytic[i], 1.0, 2e-5) << "z = " << s.z[i];
  }
  // The drift accumulates particles where D* + B* U* is small (the cold walls here).
  EXPECT_GT(s.density[0].front(), s.density[0][s.z.size() / 2]);
}

TEST(DriftDiffusion, SteadyStateWithThermalDrift) {
  // U* = 0, T*(z) = 1 + 0.5 cos(pi z/L), D_T* = c D*: rho ∝ T*^(-c) (c = 1: uniform pressure of an
  // ideal gas). Tolerance 2e-5 relative (O(h^2) discretisation, as above).
  for (double c : {1.0, 2.0}) {
    DriftDiffusionProblem p = fickian(DriftDiffusionBoundary::no_flux_walls, 0.5);
    p.profiles.temperature = [](double z) { return 1.0 + 0.5 * std::cos(kPi * z / kLength); };
    p.profiles.diffusion = [](double z) { return 0.5 + 0.1 * std::sin(kPi * z / kLength); };
    p.profiles.thermal_diffusion = [c](double z) {
      return c * (0.5 + 0.1 * std::sin(kPi * z / kLength));
    };
    p.initial_density = [](double) { return 1.0; };
    p.output_times = {6000.0};
    const auto s = solve_drift_diffusion(p);
    double norm = 0.0;
    const int fine = 20000;
    for (int i = 0; i < fine; ++i) {
      const double z = -0.5 * kLength + (i + 0.5) * kLength / fine;
      norm += std::pow(1.0 + 0.5 * std::cos(kPi * z / kLength), -c) * kLength / fine;
    }
    for (std::size_t i = 0; i < s.z.size(); ++i) {
      const double exact =
          kLength / norm * std::pow(1.0 + 0.5 * std::cos(kPi * s.z[i] / kLength), -c);
      EXPECT_NEAR(s.density[0][i] / exact, 1.0, 2e-5) << "c = " << c << " z = " << s.z[i];
    }
  }
}

TEST(DriftDiffusion, BadInputIsAnError) {
  auto p = fickian(DriftDiffusionBoundary::no_flux_walls, 0.5);
  p.output_times = {1.0};
  auto q = p;
  q.profiles.mobility = [](double) { return 1.0; };
  q.profiles.potential = [](double) { return -0.6; };  // D + B U = -0.1 < 0: backward diffusion
  EXPECT_THROW(solve_drift_diffusion(q), std::invalid_argument);
  q = p;
  q.cells = 10;  // h = 3: ln T jumps by 6 per cell -> negative face weight
  q.profiles.temperature = [](double z) { return std::exp(2.0 * z); };
  EXPECT_THROW(solve_drift_diffusion(q), std::invalid_argument);
  q = p;
  q.profiles.diffusion = nullptr;
  EXPECT_THROW(solve_drift_diffusion(q), std::invalid_argument);
  q = p;
  q.profiles.diffusion = [](double) { return -1.0; };
  EXPECT_THROW(solve_drift_diffusion(q), std::invalid_argument);
  q = p;
  q.output_times = {2.0, 1.0};
  EXPECT_THROW(solve_drift_diffusion(q), std::invalid_argument);
  q = p;
  q.initial_density = [](double) { return -1.0; };
  EXPECT_THROW(solve_drift_diffusion(q), std::invalid_argument);
  q = p;
  q.boundary = DriftDiffusionBoundary::periodic;
  EXPECT_THROW(drift_diffusion_discrete_steady_state(q, 1.0), std::invalid_argument);
  q = p;
  q.profiles.temperature = [](double) { return std::nan(""); };
  EXPECT_THROW(solve_drift_diffusion(q), std::invalid_argument);
}

}  // namespace
}  // namespace granular::theory
