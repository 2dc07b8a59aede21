/// @file bench_theory.cpp
/// Speed goals (theory/README.md): T*_LSJC over 100 phi points < 0.1 ms; one Gaussian-closure
/// solve < 10 ms; one drift-diffusion solve on 200 cells < 1 s. Plus the contact ODE and the
/// mixing series for reference. Run in Release with --benchmark_repetitions=5.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "theory/contact.hpp"
#include "theory/drift_diffusion.hpp"
#include "theory/gaussian_closure.hpp"
#include "theory/mixing_series.hpp"
#include "theory/mixture.hpp"
#include "theory/radial_distribution.hpp"
#include "theory/simple_shear.hpp"

namespace th = granular::theory;

static void BM_LsjcTemperature100Phi(benchmark::State& state) {
  const th::RadialDistribution cs{th::G0Model::carnahan_starling};
  for (auto _ : state) {
    double sum = 0.0;
    for (int i = 0; i < 100; ++i) sum += th::lsjc_temperature(0.01 + 0.0054 * i, 0.93, cs);
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_LsjcTemperature100Phi)->Unit(benchmark::kMicrosecond);

static void BM_GaussianClosureSolve(benchmark::State& state) {
  const double phi = static_cast<double>(state.range(0)) / 100.0;
  const double chi = th::g0({th::G0Model::carnahan_starling}, phi);
  int iterations = 0;
  for (auto _ : state) {
    const auto r = th::gaussian_closure_simple_shear(phi, 0.84, chi);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.t_star);
  }
  state.counters["newton_iterations"] = iterations;
}
BENCHMARK(BM_GaussianClosureSolve)->Arg(1)->Arg(30)->Arg(55)->Unit(benchmark::kMillisecond);

/// Bounded cell L = 30 sigma, 200 cells, hot walls (T*_wall = 2 T*_centre), mixture coefficients
/// of MIXTURE_NOTE.md at phi = 0.2, e = 0.93; light upper half mixing to t* = 1000.
static void BM_DriftDiffusion200Cells(benchmark::State& state) {
  const double phi = 0.2, e = 0.93;
  const double chi = th::g0({th::G0Model::carnahan_starling}, phi);
  const double tc = th::lsjc_temperature(phi, e, chi);
  const auto temperature = [tc](double z) { return tc * (1.0 + (z / 15.0) * (z / 15.0)); };
  th::DriftDiffusionProblem p;
  p.z_min = -15.0;
  p.z_max = 15.0;
  p.cells = 200;
  p.profiles.temperature = temperature;
  p.profiles.diffusion = [=](double z) {
    return th::binary_mixture_coefficients(phi, e, chi, temperature(z)).self_diffusion;
  };
  p.profiles.thermal_diffusion = [=](double z) {
    return th::binary_mixture_coefficients(phi, e, chi, temperature(z)).thermal_diffusion;
  };
  p.profiles.mobility = [=](double z) {
    return th::binary_mixture_coefficients(phi, e, chi, temperature(z)).mobility;
  };
  p.profiles.potential = [=](double z) {
    return th::binary_mixture_coefficients(phi, e, chi, temperature(z)).potential;
  };
  p.initial_density = [](double z) { return z > 0.0 ? 1.0 : 0.0; };
  p.output_times = {10.0, 100.0, 1000.0};
  long steps = 0;
  for (auto _ : state) {
    const auto s = th::solve_drift_diffusion(p);
    steps = s.steps;
    benchmark::DoNotOptimize(s.density.back().front());
  }
  state.counters["cvode_steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_DriftDiffusion200Cells)->Unit(benchmark::kMillisecond);

static void BM_DampedHertzContact(benchmark::State& state) {
  const double m = th::sphere_mass(2500.0, 4.8e-3);
  const auto law = th::damped_hertz_law(2.24e9, th::HertzDampingCoefficient{});
  for (auto _ : state) {
    const auto r = th::integrate_contact(law, m, 2.19);
    benchmark::DoNotOptimize(r.restitution);
  }
}
BENCHMARK(BM_DampedHertzContact)->Unit(benchmark::kMicrosecond);

static void BM_MixingSeriesEarlyTime(benchmark::State& state) {
  for (auto _ : state) {
    const auto s = th::fickian_mixing_fraction(th::MixingGeometry::no_flux_walls, 0.37, 1.0, 0.05,
                                               0.034, 1e-12);
    benchmark::DoNotOptimize(s.value);
  }
}
BENCHMARK(BM_MixingSeriesEarlyTime)->Unit(benchmark::kMicrosecond);
