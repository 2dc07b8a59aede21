// Speed against error of the DEM integrators (velocity Verlet, Dormand-Prince 5(4) fixed and
// adaptive). Prints one CSV table on stdout:
//   case,integrator,dt_over_tc,rtol,force_evaluations,wall_s,err_e,err_tc,err_stress
// Part A, binary collision of 4.8 mm glass beads at 0.56 m/s: errors of e and t_c against the
// closed forms (linear Kelvin; elastic Hertz) or against an rtol = 1e-12 adaptive reference
// (damped Hertz, no closed form). Part B, a sheared packing (N = 500, phi = 0.55, linear Kelvin,
// Lees-Edwards, gamma_dot = 20 1/s): from one pre-sheared state, the shear stress P_xz and T*
// averaged over a strain of 0.05 against a dt = t_c/2000 Dormand-Prince reference (short
// window, so that trajectories have not yet decorrelated). Usage: dem_speed_error [--quick]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/core/constants.hpp"
#include "sim/dem/binary_collision.hpp"
#include "sim/dem/contact/hertz.hpp"
#include "sim/dem/contact/linear_kelvin.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/make_engine.hpp"

namespace {

using namespace granular;

struct Method {
  const char* integrator;
  double rtol;  // 0 = fixed step
};

void binary_part(const std::vector<double>& fractions) {
  const double sigma = 4.8e-3, rho = 2500.0, m = rho * core::kPi * sigma * sigma * sigma / 6.0;
  const double v = 0.56;
  const auto kel = dem::contact::linear_kelvin_collision(6e4, 0.5 * m * 3162.0, 0.5 * m);
  const auto hz = dem::contact::hertz_collision(0.5 * m, 2.24e9, v);
  for (const char* model : {"linear", "hertz_elastic", "hertz_damped"}) {
    dem::BinaryCollisionSetup s;
    s.normal_speed = v;
    s.record_curve = false;
    s.params.normal_model = std::string(model) == "linear" ? "linear" : "hertz";
    if (std::string(model) == "hertz_elastic") s.params.hertz_gn_a1 = s.params.hertz_gn_a2 = 0.0;
    double e_ref = 0.0, tc_ref = 0.0;
    if (std::string(model) == "linear") {
      e_ref = kel.restitution;
      tc_ref = kel.contact_time;
    } else if (std::string(model) == "hertz_elastic") {
      e_ref = 1.0;
      tc_ref = hz.contact_time;
    } else {
      auto r = s;
      r.params.integrator = "dopri5";
      r.params.rtol = 1e-12;
      r.params.atol = 1e-14;
      const auto ref = dem::simulate_binary_collision(r);
      e_ref = ref.restitution;
      tc_ref = ref.contact_time;
    }
    auto emit = [&](const char* integ, double frac, double rtol) {
      auto c = s;
      c.params.integrator = integ;
      c.params.rtol = rtol;
      c.params.dt_fraction_of_tc = frac;
      c.params.atol = rtol * 1e-3;
      // Repeat for a measurable wall time.
      const int reps = 200;
      dem::BinaryCollisionResult r;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < reps; ++k) r = dem::simulate_binary_collision(c);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
      std::printf("binary_%s,%s,%g,%g,%lld,%.3e,%.3e,%.3e,\n", model, integ, rtol > 0 ? 0.0 : frac,
                  rtol, static_cast<long long>(r.force_evaluations), wall,
                  std::abs(r.restitution / e_ref - 1.0), std::abs(r.contact_time / tc_ref - 1.0));
    };
    for (double f : fractions) {
      emit("verlet", f, 0.0);
      emit("dopri5", f, 0.0);
    }
    for (double rtol : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) emit("dopri5", 100.0, rtol);
  }
}

core::Scene packing_scene() {
  core::Scene s;
  s.engine = core::EngineKind::kDem;
  s.particles.count = 500;
  s.particles.diameter = 4.8e-3;
  s.particles.density = 2500.0;
  s.particles.mass = 2500.0 * core::kPi * std::pow(4.8e-3, 3) / 6.0;
  s.particles.solid_fraction = 0.55;
  s.boundary = core::LeesEdwards{20.0};
  s.dem.normal_model = "linear";
  s.run.duration = 1.0;
  return s;
}

struct Window {
  double pxz = 0.0, t = 0.0;
  std::int64_t evals = 0;
  double wall = 0.0;
};

Window measure(const core::Scene& sc, const core::ParticleState& start,
               const core::RestartExtra& extra, double strain, int samples) {
  auto e = dem::make_engine(sc, start);
  (void)extra;
  const double t0 = e->time();
  const auto c0 = e->counters();
  Window w;
  const double vol = start.box.length.prod();
  const auto wall0 = std::chrono::steady_clock::now();
  for (int k = 1; k <= samples; ++k) {
    e->advance_to(t0 + strain * k / samples);
    const auto& s = e->state();
    double kin = 0.0, temp = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double cx = s.v[i][0] - s.box.shear_rate * s.x[i][2];
      kin += cx * s.v[i][2];
      temp += (cx * cx + s.v[i][1] * s.v[i][1] + s.v[i][2] * s.v[i][2]) / 3.0;
    }
    const core::Mat3 vir = e->contact_virial();
    w.pxz += (kin + vir(0, 2)) / vol / samples;
    w.t += temp / static_cast<double>(s.size()) / samples;
  }
  w.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  w.evals = e->counters().force_evaluations - c0.force_evaluations;
  return w;
}

void packing_part(const std::vector<double>& fractions, double pre_strain) {
  core::Scene sc = packing_scene();
  // Pre-shear from the FCC start with the default step so that contacts and T* develop.
  auto pre = dem::make_engine(sc, 1);
  pre->advance_to(pre_strain);
  const core::ParticleState start = pre->state();
  const core::RestartExtra none;
  const double tc = dem::contact::linear_kelvin_collision(
                        6e4, 0.5 * sc.particles.mass * 3162.0, 0.5 * sc.particles.mass)
                        .contact_time;
  const double strain = 0.05;
  const int samples = 50;
  auto ref_sc = sc;
  ref_sc.dem.integrator = "dopri5";
  ref_sc.dem.rtol = 0.0;
  ref_sc.dem.dt = tc / 2000.0;
  const Window ref = measure(ref_sc, start, none, strain, samples);
  auto emit = [&](const char* integ, double frac, double rtol) {
    auto c = sc;
    c.dem.integrator = integ;
    c.dem.rtol = rtol;
    c.dem.dt = rtol > 0.0 ? 0.0 : tc / frac;
    c.dem.dt_fraction_of_tc = frac;
    const Window w = measure(c, start, none, strain, samples);
    std::printf("packing,%s,%g,%g,%lld,%.3e,,%.3e,%.3e\n", integ, rtol > 0 ? 0.0 : frac, rtol,
                static_cast<long long>(w.evals), w.wall, std::abs(w.t / ref.t - 1.0),
                std::abs(w.pxz / ref.pxz - 1.0));
  };
  for (double f : fractions) {
    emit("verlet", f, 0.0);
    emit("dopri5", f, 0.0);
  }
  for (double rtol : {1e-4, 1e-6}) emit("dopri5", 100.0, rtol);
  std::fprintf(stderr, "packing reference: P_xz* = %.5g, T* = %.5g\n",
               ref.pxz * core::kPi / 6.0, ref.t);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::printf("case,integrator,dt_over_tc,rtol,force_evaluations,wall_s,err_e,err_tc,err_stress\n");
  binary_part(quick ? std::vector<double>{20, 100} : std::vector<double>{10, 20, 50, 100, 200, 500, 1000});
  packing_part(quick ? std::vector<double>{50, 100} : std::vector<double>{25, 50, 100, 200, 400},
               quick ? 0.2 : 1.0);
  return 0;
}
