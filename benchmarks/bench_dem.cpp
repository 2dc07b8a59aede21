// DEM engine throughput (particle-steps per second) under Lees-Edwards shear: the paper's dense
// case (10,187 glass beads of 4.76 mm, phi ~ 0.586, gamma_dot = 20 1/s), frictionless Hertz and
// Hertz-Mindlin (mu = 0.4), velocity Verlet at dt = t_c/100, on 1 and 2 threads.
// The packing is sheared for 3000 steps before timing, so contacts are developed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "sim/core/constants.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/make_engine.hpp"

namespace {

using namespace granular;

core::Scene paper_scene(const char* tangential, int threads) {
  core::Scene s;
  s.engine = core::EngineKind::kDem;
  s.particles.count = 10187;
  s.particles.diameter = 4.76e-3;
  s.particles.density = 2500.0;
  s.particles.mass = 2500.0 * core::kPi * std::pow(4.76e-3, 3) / 6.0;
  s.particles.solid_fraction = 0.586;
  s.boundary = core::LeesEdwards{20.0};
  s.dem.normal_model = "hertz";
  s.dem.tangential_model = tangential;
  s.dem.mu = std::string(tangential) == "none" ? 0.0 : 0.4;
  s.dem.threads = threads;
  s.run.duration = 1.0;
  return s;
}

void run(benchmark::State& state, const char* tangential) {
  const int threads = static_cast<int>(state.range(0));
  const core::Scene sc = paper_scene(tangential, threads);
  auto engine = dem::make_engine(sc, 1);
  auto& d = dynamic_cast<dem::DemEngine&>(*engine);
  const double dt = d.time_step();
  engine->advance_to(3000 * dt);
  const auto n = static_cast<double>(sc.particles.count);
  std::int64_t steps = 0;
  const auto c0 = engine->counters();
  for (auto _ : state) {
    engine->advance_to(engine->time() + 100 * dt);
    steps += 100;
  }
  const auto c1 = engine->counters();
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(n * static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["contacts_per_particle"] =
      2.0 * static_cast<double>(d.contacts().size()) / n;
  state.counters["list_builds"] = static_cast<double>(d.list_builds());
  state.counters["new_contacts_per_step"] =
      static_cast<double>(c1.collisions - c0.collisions) / static_cast<double>(steps);
}

void BM_DemHertzFrictionless(benchmark::State& s) { run(s, "none"); }
void BM_DemHertzMindlin(benchmark::State& s) { run(s, "mindlin"); }

}  // namespace

BENCHMARK(BM_DemHertzFrictionless)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DemHertzMindlin)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
