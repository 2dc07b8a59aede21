#pragma once
// Shared by bench_dem and dem_bench_state: the paper's dense DEM case (10,187 glass beads of
// 4.76 mm, rho 2500, phi 0.586, Lees-Edwards shear at 20 1/s, Hertz K_n = 2.24e9 Pa m^1/2),
// with a damping law that LAMMPS has too (Tsuji, e = 0.84; LAMMPS `damping tsuji 0.782187`,
// see sim/dem/README.md) and a FIXED time step, so that the LAMMPS deck can use the same dt.
//
// State file (text, reduced units: length sigma, time 1/gamma_dot; written by dem_bench_state,
// read by bench_dem and benchmarks/lammps/state_to_lammps.py):
//   # granular-dem-bench-state v1
//   N <n>
//   sigma_m <sigma [m]>
//   shear_rate_per_s <gamma_dot [1/s]>
//   time <t*>
//   box <Lx> <Ly> <Lz>
//   le_offset <x offset of the z+Lz image, in [0, Lx)>
//   strain <accumulated shear strain of the state's history>
//   tangential <none|mindlin>
//   then n lines: x y z vx vy vz wx wy wz  (positions in [-L/2, L/2), lab-frame velocities)
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

#include "sim/core/constants.hpp"
#include "sim/core/scene.hpp"
#include "sim/core/state.hpp"

namespace granular::bench {

inline constexpr double kBenchDtSeconds = 1.2e-7;  // ~ t_c/100 at the flow's impact speeds

inline core::Scene paper_scene(const std::string& tangential, int threads) {
  core::Scene s;
  s.engine = core::EngineKind::kDem;
  s.particles.count = 10187;
  s.particles.diameter = 4.76e-3;
  s.particles.density = 2500.0;
  s.particles.mass = 2500.0 * core::kPi * std::pow(4.76e-3, 3) / 6.0;
  s.particles.solid_fraction = 0.586;
  s.boundary = core::LeesEdwards{20.0};
  s.dem.normal_model = "hertz";
  s.dem.hertz_damping = "restitution";
  s.dem.restitution = 0.84;
  s.dem.tangential_model = tangential;
  s.dem.tangential_damping_ratio = 0.5;
  s.dem.mu = tangential == "none" ? 0.0 : 0.4;
  s.dem.dt = kBenchDtSeconds;
  s.dem.threads = threads;
  s.run.duration = 1.0;
  return s;
}

struct SavedState {
  core::ParticleState state;
  double strain = 0.0;
  std::string tangential;
};

inline void write_state(const std::string& path, const core::ParticleState& s, double sigma,
                        double gamma_dot, double strain, const std::string& tangential) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << std::setprecision(17);
  f << "# granular-dem-bench-state v1\n";
  f << "N " << s.size() << "\nsigma_m " << sigma << "\nshear_rate_per_s " << gamma_dot
    << "\ntime " << s.time << "\nbox " << s.box.length[0] << ' ' << s.box.length[1] << ' '
    << s.box.length[2] << "\nle_offset " << s.box.le_offset << "\nstrain " << strain
    << "\ntangential " << tangential << '\n';
  for (std::size_t i = 0; i < s.size(); ++i) {
    const core::Vec3 w = s.omega.empty() ? core::Vec3::Zero() : s.omega[i];
    f << s.x[i][0] << ' ' << s.x[i][1] << ' ' << s.x[i][2] << ' ' << s.v[i][0] << ' '
      << s.v[i][1] << ' ' << s.v[i][2] << ' ' << w[0] << ' ' << w[1] << ' ' << w[2] << '\n';
  }
  if (!f) throw std::runtime_error("write failed: " + path);
}

inline SavedState read_state(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("DEM bench state file not found or unreadable: '" + path + "'");
  std::string line, key;
  std::getline(f, line);
  if (line.rfind("# granular-dem-bench-state v1", 0) != 0)
    throw std::runtime_error(path + ": not a granular-dem-bench-state v1 file");
  SavedState out;
  core::ParticleState& s = out.state;
  std::size_t n = 0;
  for (int k = 0; k < 8; ++k) {
    f >> key;
    if (key == "N") f >> n;
    else if (key == "sigma_m" || key == "shear_rate_per_s") { double d; f >> d; }
    else if (key == "time") f >> s.time;
    else if (key == "box") f >> s.box.length[0] >> s.box.length[1] >> s.box.length[2];
    else if (key == "le_offset") f >> s.box.le_offset;
    else if (key == "strain") f >> out.strain;
    else if (key == "tangential") f >> out.tangential;
    else throw std::runtime_error(path + ": unexpected header key " + key);
  }
  s.box.shear_rate = 1.0;
  s.x.resize(n); s.v.resize(n); s.omega.resize(n);
  s.image.assign(n, core::Int3::Zero());
  s.le_shift_x.assign(n, 0.0);
  s.species.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    f >> s.x[i][0] >> s.x[i][1] >> s.x[i][2] >> s.v[i][0] >> s.v[i][1] >> s.v[i][2] >>
        s.omega[i][0] >> s.omega[i][1] >> s.omega[i][2];
  if (!f || n == 0) throw std::runtime_error(path + ": truncated state file");
  return out;
}

}  // namespace granular::bench
