/// Event-driven engine throughput (Google Benchmark). Release build; run with
///   build/bench/benchmarks/bench_edmd --benchmark_repetitions=5 --benchmark_report_aggregates_only
/// Collisions and cell-transit events are counted separately in every figure.
#include <benchmark/benchmark.h>

#include <fstream>
#include <string>

#include "sim/edmd/engine.hpp"

namespace granular {
namespace {

/// The workload: smooth spheres, constant e = 0.93, Lees-Edwards simple shear.
core::Scene shear_scene(std::int64_t n, double phi) {
  core::Scene s;
  s.particles.count = n;
  s.particles.diameter = 4.8e-3;
  s.particles.density = 2500.0;
  s.particles.mass = 2500.0 * 3.141592653589793 * std::pow(4.8e-3, 3) / 6.0;
  s.particles.solid_fraction = phi;
  s.restitution = core::ConstantRestitution{0.93};
  s.boundary = core::LeesEdwards{2.0};
  s.initial.melt_collisions_per_particle = 5.0;
  s.run.duration = 1.0;
  s.seed = 5;
  return s;
}

double resident_bytes() {
  std::ifstream f("/proc/self/statm");
  double pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * 4096.0;
}

void run_events(benchmark::State& state, std::int64_t n, double phi, std::int64_t events) {
  const double rss0 = resident_bytes();
  auto engine = edmd::make_engine(shear_scene(n, phi));
  const double rss1 = resident_bytes();
  // Reach the sheared steady state (about 10 strain units) before timing; the largest systems
  // get 2 strain units (time per event is insensitive to the exact state once sheared).
  double t = 0.0;
  const double warmup = n >= 100000 ? 2.0 : 10.0;
  while (t < warmup) engine->advance_to(t += 0.5);
  std::int64_t collisions = 0, all = 0, crossings = 0;
  for (auto _ : state) {
    const auto c0 = engine->counters();
    while (engine->counters().events - c0.events < events) engine->advance_to(t += 0.01);
    const auto c1 = engine->counters();
    collisions += c1.collisions - c0.collisions;
    all += c1.events - c0.events;
    crossings += c1.cell_crossings - c0.cell_crossings;
  }
  state.counters["collisions_per_s"] =
      benchmark::Counter(static_cast<double>(collisions), benchmark::Counter::kIsRate);
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(all), benchmark::Counter::kIsRate);
  state.counters["ns_per_event"] = benchmark::Counter(
      static_cast<double>(all), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["crossing_fraction"] = static_cast<double>(crossings) / static_cast<double>(all);
  state.counters["engine_bytes_per_particle"] =
      static_cast<double>(engine->memory_bytes()) / static_cast<double>(n);
  state.counters["rss_bytes_per_particle"] = (rss1 - rss0) / static_cast<double>(n);
}

void BM_ShearN1e4(benchmark::State& state) {
  run_events(state, 10000, static_cast<double>(state.range(0)) / 100.0, 2'000'000);
}
BENCHMARK(BM_ShearN1e4)->Arg(20)->Arg(40)->Arg(56)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ScalingPhi040(benchmark::State& state) {
  run_events(state, state.range(0), 0.40, 2'000'000);
}
BENCHMARK(BM_ScalingPhi040)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace granular
