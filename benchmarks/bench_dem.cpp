// DEM engine throughput (particle-steps per second) under Lees-Edwards shear in a STEADY SHEARED
// STATE WITH CONTACTS: the paper's dense case (10,187 glass beads of 4.76 mm, phi ~ 0.586,
// gamma_dot = 20 1/s), Hertz with Tsuji damping (e = 0.84), frictionless or Hertz-Mindlin
// (mu = 0.4), velocity Verlet at a fixed dt = 1.2e-7 s (~t_c/100), on 1 and 2 threads.
//
// Each case starts from a saved sheared state (benchmarks/dem_bench_state.cpp writes it; the
// LAMMPS deck benchmarks/lammps/in.bench_state starts from the same file):
//   GRANULAR_DEM_BENCH_STATE_NONE     state for the frictionless case
//   GRANULAR_DEM_BENCH_STATE_MINDLIN  state for the Mindlin case
// (GRANULAR_DEM_BENCH_STATE sets both). The run fails (exit 2) if a file is missing.
// It re-shears GRANULAR_DEM_BENCH_RESHEAR steps (default 1000; rebuilds the tangential springs,
// which the file does not hold) untimed, then times GRANULAR_DEM_BENCH_WINDOW steps (default
// 3000) in chunks of 500, sampling Z = 2 contacts / N between chunks (outside the timer).
// Counters: particle_steps_per_s, Z (mean of the samples), Z_start, Z_end, list_builds.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "benchmarks/dem_bench_state.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/make_engine.hpp"

namespace {

using namespace granular;

long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atol(v) : fallback;
}

std::string state_path(const std::string& tangential) {
  const std::string specific =
      tangential == "none" ? "GRANULAR_DEM_BENCH_STATE_NONE" : "GRANULAR_DEM_BENCH_STATE_MINDLIN";
  const char* v = std::getenv(specific.c_str());
  if (v == nullptr || *v == '\0') v = std::getenv("GRANULAR_DEM_BENCH_STATE");
  if (v == nullptr || *v == '\0') {
    std::fprintf(stderr,
                 "bench_dem: set %s (or GRANULAR_DEM_BENCH_STATE) to a sheared state file made "
                 "by dem_bench_state (commands: benchmarks/lammps/run_compare.sh)\n",
                 specific.c_str());
    std::exit(2);
  }
  return v;
}

const bench::SavedState& saved(const std::string& tangential) {
  static std::unique_ptr<bench::SavedState> none, mindlin;
  auto& slot = tangential == "none" ? none : mindlin;
  if (!slot) {
    try {
      slot = std::make_unique<bench::SavedState>(bench::read_state(state_path(tangential)));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_dem: %s\n", e.what());
      std::exit(2);
    }
  }
  return *slot;
}

void run(benchmark::State& state, const char* tangential) {
  const int threads = static_cast<int>(state.range(0));
  const core::Scene sc = bench::paper_scene(tangential, threads);
  const bench::SavedState& st = saved(tangential);
  const long reshear = env_long("GRANULAR_DEM_BENCH_RESHEAR", 1000);
  const long window = env_long("GRANULAR_DEM_BENCH_WINDOW", 3000);
  const long chunk = 500;
  const auto n = static_cast<double>(st.state.size());
  double seconds = 0.0, z_sum = 0.0, z_start = 0.0, z_end = 0.0;
  long steps = 0, z_count = 0;
  std::int64_t builds = 0;
  for (auto _ : state) {
    auto engine = dem::make_engine(sc, st.state);
    auto& d = dynamic_cast<dem::DemEngine&>(*engine);
    const double dt = d.time_step();
    const double t0 = engine->time();
    engine->advance_to(t0 + static_cast<double>(reshear) * dt);
    const std::int64_t b0 = d.list_builds();
    double it_seconds = 0.0;
    z_start = engine->contact_number();
    z_sum += z_start;
    ++z_count;
    for (long done = 0; done < window; done += chunk) {
      const long k = std::min(chunk, window - done);
      const auto c0 = std::chrono::steady_clock::now();
      engine->advance_to(t0 + static_cast<double>(reshear + done + k) * dt);
      it_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
      z_end = engine->contact_number();
      z_sum += z_end;
      ++z_count;
    }
    state.SetIterationTime(it_seconds);
    seconds += it_seconds;
    steps += window;
    builds += d.list_builds() - b0;
  }
  state.counters["particle_steps_per_s"] = n * static_cast<double>(steps) / seconds;
  state.counters["Z"] = z_sum / static_cast<double>(z_count);
  state.counters["Z_start"] = z_start;
  state.counters["Z_end"] = z_end;
  state.counters["list_builds"] = static_cast<double>(builds);
  state.counters["window_steps"] = static_cast<double>(window);
}

void BM_DemHertzFrictionless(benchmark::State& s) { run(s, "none"); }
void BM_DemHertzMindlin(benchmark::State& s) { run(s, "mindlin"); }

}  // namespace

BENCHMARK(BM_DemHertzFrictionless)->Arg(1)->Arg(2)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DemHertzMindlin)->Arg(1)->Arg(2)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
