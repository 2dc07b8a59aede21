// Makes the sheared steady state that bench_dem and the LAMMPS deck start from.
// Usage: dem_bench_state OUT.txt TANGENTIAL(none|mindlin) STRAIN [IN.txt] [THREADS]
// Starts from the engine's FCC-melt initial state (or from IN.txt), shears by STRAIN at the
// bench's fixed dt and prints the contact number Z = 2 contacts / N every 0.01 of strain.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "benchmarks/dem_bench_state.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/make_engine.hpp"

int main(int argc, char** argv) {
  using namespace granular;
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s OUT.txt none|mindlin STRAIN [IN.txt|-] [THREADS]\n", argv[0]);
    return 2;
  }
  const std::string out = argv[1], tangential = argv[2];
  const double strain = std::atof(argv[3]);
  const std::string in = argc > 4 ? argv[4] : "-";
  const int threads = argc > 5 ? std::atoi(argv[5]) : 1;
  const core::Scene sc = bench::paper_scene(tangential, threads);
  double strain0 = 0.0;
  std::unique_ptr<core::Engine> engine;
  if (in == "-") {
    engine = dem::make_engine(sc, 2002);
  } else {
    const bench::SavedState st = bench::read_state(in);
    strain0 = st.strain;
    engine = dem::make_engine(sc, st.state);
  }
  auto& d = dynamic_cast<dem::DemEngine&>(*engine);
  std::printf("# dt* = %.6g (dt = %.6g s), start strain %.4f, tangential %s\n", d.time_step(),
              d.time_step() / 20.0, strain0, tangential.c_str());
  std::printf("# strain_total  Z  max_overlap  wall_s\n");
  const auto t0 = std::chrono::steady_clock::now();
  const double t_start = engine->time();
  for (int k = 1; k <= static_cast<int>(std::lround(strain / 0.01)); ++k) {
    engine->advance_to(t_start + 0.01 * k);  // reduced time = strain (time unit 1/gamma_dot)
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%.3f %.4f %.4f %.1f\n", strain0 + 0.01 * k, engine->contact_number(),
                d.max_overlap(), w);
    std::fflush(stdout);
  }
  bench::write_state(out, engine->state(), sc.particles.diameter, 20.0,
                     strain0 + (engine->time() - t_start), tangential);
  std::printf("# wrote %s (Z = %.4f)\n", out.c_str(), engine->contact_number());
  return 0;
}
