#include "sim/io/handover.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "sim/core/engine.hpp"
#include "sim/core/error.hpp"
#include "sim/core/observables/periodic_geometry.hpp"
#include "sim/core/state_check.hpp"
#include "sim/core/walls.hpp"
#include "sim/io/checkpoint.hpp"
#include "sim/io/particle_file.hpp"
#include "sim/io/scene_file.hpp"

namespace granular::io {
namespace {

constexpr double kGeometryTolerance = 1e-9;  ///< relative, box edges and wall sites
constexpr double kOverlapTolerance = 1e-9;   ///< hard spheres, in sigma
/// Relative, box edges and diameters of text files (ASE writes 8 decimals, LAMMPS 16 digits).
constexpr double kFileTolerance = 1e-6;

[[noreturn]] void mismatch(const std::string& path, const std::string& what) {
  throw core::SceneError("initial.from", '"' + path + '"', what);
}

bool close(double a, double b, double scale) {
  return std::abs(a - b) <= kGeometryTolerance * std::max(1.0, scale);
}

/// Grains against the wall particles (at their shifted positions) and the backstops.
void check_wall_overlaps(const core::ParticleState& s, const std::vector<core::Wall>& walls) {
  const core::Vec3& L = s.box.length;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const core::Wall& wall = walls[w];
    const double contact = 0.5 * (1.0 + wall.diameter);
    for (std::size_t i = 0; i < s.size(); ++i) {
      const core::Vec3& x = s.x[i];
      if (wall.side * (x[2] - wall.backstop_contact_z()) > kOverlapTolerance)
        throw core::SimulationError("particle " + std::to_string(i) + " at z = " +
                                    core::format_value(x[2]) + " lies beyond the " +
                                    (w == 0 ? "bottom" : "top") + " wall's backstop");
      if (std::abs(x[2] - wall.plane_z) > contact + 1.0) continue;
      for (std::size_t k = 0; k < wall.sites.size(); ++k) {
        core::Vec3 d = x - wall.sites[k];
        d[0] -= s.box.wall_shift_x[w];
        d[0] -= L[0] * std::round(d[0] / L[0]);
        d[1] -= L[1] * std::round(d[1] / L[1]);
        if (d.norm() < contact - kOverlapTolerance)
          throw core::SimulationError(
              "particle " + std::to_string(i) + " overlaps wall particle " + std::to_string(k) +
              " of the " + (w == 0 ? "bottom" : "top") + " wall: centre distance " +
              core::format_value(d.norm()) + " < contact distance " + core::format_value(contact));
      }
    }
  }
}

/// d folded into [0, l).
double fold(double d, double l) {
  d -= l * std::floor(d / l);
  if (d >= l) d -= l;
  return d;
}

/// The engines' own checks of a start state, with the file named: overlaps (hard spheres: none;
/// DEM: the engine refuses more than its max_overlap), species, finite values.
void check(const core::ParticleState& s, const core::Scene& target,
           const std::vector<core::Wall>& walls, const std::string& path) {
  core::StateCheckOptions opt;
  opt.species_count = std::max<std::size_t>(1, target.particles.species.size());
  opt.hard_spheres = target.engine == core::EngineKind::kEdmd;
  opt.overlap_tolerance = kOverlapTolerance;
  try {
    core::check_state(s, opt);
    if (opt.hard_spheres) check_wall_overlaps(s, walls);
  } catch (const core::SimulationError& e) {
    throw core::SimulationError("initial.from '" + path + "': " + e.what());
  }
}

/// The size of a file's unit "<factor> <symbol>" (or "<symbol>") in SI.
double unit_size(const ParticleFile& f, const std::string& unit, const std::string& symbol) {
  std::istringstream in(unit);
  std::vector<std::string> w;
  for (std::string t; in >> t;) w.push_back(t);
  double factor = 1.0;
  if (w.size() == 2) {
    char* end = nullptr;
    factor = std::strtod(w[0].c_str(), &end);
    if (end != w[0].c_str() + w[0].size() || !(factor > 0.0)) w.clear();
  }
  if (w.empty() || w.size() > 2 || w.back() != symbol)
    mismatch(f.path, "its unit '" + unit + "' is not '<factor> " + symbol + "'");
  return factor;
}

/// A state written by another code (extended XYZ or LAMMPS data), as the start of `target`.
core::ParticleState state_from_file(const core::Scene& target, const ParticleFile& f) {
  const std::string& path = f.path;
  const std::size_t n = f.x.size();
  if (n != static_cast<std::size_t>(target.particles.count))
    mismatch(path, "holds " + std::to_string(n) + " particles, the scene " +
                       std::to_string(target.particles.count) + " (particles.count)");
  const core::UnitSystem ut = core::reduced_units(target);
  // The file's length and time units, in the scene's reduced units.
  double len = 1.0, tim = 1.0;
  if (target.initial.from_units == core::InitialState::FileUnits::kSi) {
    len = 1.0 / ut.length;
    tim = 1.0 / ut.time;
  } else {
    if (!f.length_unit.empty()) len = unit_size(f, f.length_unit, "m") / ut.length;
    if (!f.time_unit.empty()) tim = unit_size(f, f.time_unit, "s") / ut.time;
  }
  const std::string units_hint =
      target.initial.from_units == core::InitialState::FileUnits::kSi
          ? " (read in m and s: initial.from_units = \"si\")"
          : " (read in sigma and the scene's time unit; a file in m and s needs "
            "initial.from_units = \"si\")";

  const core::Vec3 lt = target.box_lengths() / ut.length;
  const core::Vec3 lf = f.length * len;
  for (int d = 0; d < 3; ++d)
    if (!(std::abs(lf[d] - lt[d]) <= kFileTolerance * lt[d])) {
      std::string hint;
      if (!target.bounded()) {
        const double phi = static_cast<double>(n) * std::acos(-1.0) / 6.0 / (lf[0] * lf[1] * lf[2]);
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "; its box holds phi = %.17g with aspect %.17g : %.17g : 1 (particles.solid_fraction, "
                      "particles.box_aspect)", phi, lf[0] / lf[2], lf[1] / lf[2]);
        hint = buf;
      }
      mismatch(path, "its box edge " + std::to_string(d) + " is " + core::format_value(lf[d]) +
                         " sigma, the scene's " + core::format_value(lt[d]) + " sigma" + units_hint + hint);
    }
  core::ParticleState s;
  s.time = 0.0;
  s.box.length = lt;
  s.box.shear_rate = target.shear_rate() * ut.time;
  s.box.bounded = target.bounded();
  const double tilt = f.tilt_xz * len;
  const bool sheared_images = !target.bounded() && target.shear_rate() != 0.0;
  if (sheared_images) {
    s.box.le_offset = s.box.le_offset_t0 = fold(tilt, lt[0]);
  } else if (std::abs(tilt) > kFileTolerance * lt[0]) {
    mismatch(path, "its cell leans by xz = " + core::format_value(tilt) +
                       " sigma, but the scene has no Lees-Edwards images (walls or no shear)");
  }
  const std::vector<core::Wall> walls = core::make_walls(target);
  if (target.bounded()) s.box.flow_offset = 0.5 * (walls[0].velocity_x + walls[1].velocity_x);

  s.x.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    core::Vec3 r = (f.x[i] - f.lo) * len - 0.5 * lt;
    if (target.bounded() && !(std::abs(r[2]) <= 0.5 * lt[2]))
      mismatch(path, "particle " + std::to_string(i) + " lies at z = " + core::format_value(r[2]) +
                         " sigma from the centre, outside the gap between the walls");
    // Periodic images folded (Lees-Edwards across z; z untouched between walls), then the
    // rounding edge r = L/2 moved to -L/2: the engines take positions in [-L/2, L/2).
    r = core::observables::fold_into_box(r, s.box);
    for (int d = 0; d < (target.bounded() ? 2 : 3); ++d)
      if (r[d] >= 0.5 * lt[d]) r[d] -= lt[d];
    s.x[i] = r;
  }
  for (std::size_t i = 0; i < f.diameter.size(); ++i)
    if (!(std::abs(f.diameter[i] * len - 1.0) <= kFileTolerance))
      mismatch(path, "particle " + std::to_string(i) + " has diameter " +
                         core::format_value(f.diameter[i] * len) + " sigma; the scene's particles all "
                         "have diameter sigma = " + core::format_value(ut.length) + " m" + units_hint);
  s.v.assign(n, core::Vec3::Zero());
  for (std::size_t i = 0; i < f.v.size(); ++i) s.v[i] = f.v[i] * (len / tim);
  if (!std::holds_alternative<core::Smooth>(target.tangential)) {
    s.omega.assign(n, core::Vec3::Zero());
    for (std::size_t i = 0; i < f.omega.size(); ++i) s.omega[i] = f.omega[i] / tim;
  }
  s.image.assign(n, core::Int3::Zero());
  s.le_shift_x.assign(n, 0.0);
  const std::size_t species = std::max<std::size_t>(1, target.particles.species.size());
  s.species.assign(n, 0);
  if (!f.type.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      const int sp = f.type[i] - f.type_base;
      if (sp < 0 || static_cast<std::size_t>(sp) >= species)
        mismatch(path, "particle " + std::to_string(i) + " has type " + std::to_string(f.type[i]) +
                           "; the scene has " + std::to_string(species) + " species (types " +
                           std::to_string(f.type_base) + ".." +
                           std::to_string(f.type_base + static_cast<int>(species) - 1) + ")");
      s.species[i] = static_cast<std::uint8_t>(sp);
    }
  } else if (target.initial.colouring == core::Colouring::kHalves && species > 1) {
    for (std::size_t i = 0; i < n; ++i) s.species[i] = s.x[i][2] > 0.0 ? 0 : 1;
  }
  check(s, target, walls, path);
  return s;
}

}  // namespace

core::ParticleState handover_state(const core::Scene& target, const std::string& path) {
  if (!std::filesystem::exists(path))
    mismatch(path, "no such file (give the checkpoint.h5 of an earlier run, an extended XYZ or a "
                   "LAMMPS data file; relative paths start in the current directory)");
  const std::string format = particle_file_format(path);
  try {
    if (format == "extxyz") return state_from_file(target, read_extxyz(path));
    if (format == "lammps-data") return state_from_file(target, read_lammps_data(path));
  } catch (const core::SceneError&) {
    throw;
  } catch (const core::SimulationError&) {
    throw;
  } catch (const std::runtime_error& e) {
    mismatch(path, e.what());
  }
  if (format != "checkpoint")
    mismatch(path, "unknown kind of file: give a checkpoint.h5, an extended XYZ file (.xyz, "
                   ".extxyz) or a LAMMPS data file (.data, .lmp, .lammps)");
  CheckpointData ck = read_checkpoint(path);
  core::Scene source;
  try {
    source = parse_scene(ck.scene_toml, {}, path);
  } catch (const std::exception& e) {
    mismatch(path, std::string("its scene does not parse: ") + e.what());
  }
  const std::size_t n = ck.state.size();
  if (n != static_cast<std::size_t>(target.particles.count))
    mismatch(path, "holds " + std::to_string(n) + " particles, the scene " +
                       std::to_string(target.particles.count) + " (particles.count)");
  const core::UnitSystem us = core::reduced_units(source), ut = core::reduced_units(target);
  if (!(std::abs(us.length - ut.length) <= kGeometryTolerance * ut.length))
    mismatch(path, "its particle diameter is " + core::format_value(us.length) + " m, the scene's " +
                       core::format_value(ut.length) + " m");
  if (source.bounded() != target.bounded())
    mismatch(path, std::string("its boundary is ") + (source.bounded() ? "walls" : "periodic") +
                       ", the scene's " + (target.bounded() ? "walls" : "periodic"));
  const core::Vec3 lt = target.box_lengths() / ut.length;
  for (int d = 0; d < 3; ++d)
    if (!close(ck.state.box.length[d], lt[d], lt[d]))
      mismatch(path, "its box edge " + std::to_string(d) + " is " +
                         core::format_value(ck.state.box.length[d]) + " sigma, the scene's " +
                         core::format_value(lt[d]) + " sigma (the same N, phi and box keys give the same box)");
  if (const auto* w = std::get_if<core::Walls>(&source.boundary); w && w->top_loaded())
    mismatch(path, "its top wall was loaded and spring-driven: where it stood is the engine's "
                   "state, not the scene's, and cannot be carried over yet");

  core::ParticleState s;
  s.time = 0.0;
  s.box.length = ck.state.box.length;
  s.box.shear_rate = target.shear_rate() * ut.time;
  s.box.bounded = target.bounded();
  if (!target.bounded() && target.shear_rate() != 0.0) {
    // The images across z keep the source's offset: the new run's offset starts there.
    s.box.le_offset = s.box.le_offset_t0 = fold(ck.state.box.le_offset, s.box.length[0]);
  }
  const std::vector<core::Wall> walls = core::make_walls(target);
  if (target.bounded()) {
    const std::vector<core::Wall> old = core::make_walls(source);
    for (std::size_t w = 0; w < 2; ++w) {
      bool same = old[w].sites.size() == walls[w].sites.size() &&
                  close(old[w].diameter, walls[w].diameter, 1.0) &&
                  close(old[w].plane_z, walls[w].plane_z, lt[2]);
      for (std::size_t k = 0; same && k < walls[w].sites.size(); ++k)
        same = (old[w].sites[k] - walls[w].sites[k]).norm() <= kGeometryTolerance * lt.maxCoeff();
      if (!same)
        mismatch(path, std::string("its ") + (w == 0 ? "bottom" : "top") +
                           " wall particles differ from the scene's (give the same seed and "
                           "boundary.wall_* keys)");
      // Where the source's wall stood at its last time, in [0, Lx).
      const double lx = s.box.length[0];
      s.box.wall_shift_x[w] =
          fold(ck.state.box.wall_shift_x[w] + old[w].velocity_x * ck.state.time, lx);
    }
    s.box.flow_offset = 0.5 * (walls[0].velocity_x + walls[1].velocity_x);
  }
  // Velocities in sigma / t_u and spins in 1 / t_u, t_u = 1 / gamma_dot of each scene.
  const double f = ut.time / us.time;
  s.x = std::move(ck.state.x);
  s.v = std::move(ck.state.v);
  for (auto& v : s.v) v *= f;
  const bool rough = std::holds_alternative<core::RoughWalton>(target.tangential);
  if (rough) {
    s.omega = std::move(ck.state.omega);
    if (s.omega.size() != n) s.omega.assign(n, core::Vec3::Zero());
    for (auto& w : s.omega) w *= f;
  }
  s.image.assign(n, core::Int3::Zero());
  s.le_shift_x.assign(n, 0.0);
  s.species = std::move(ck.state.species);
  check(s, target, walls, path);
  return s;
}

}  // namespace granular::io
