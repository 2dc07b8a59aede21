#include "sim/io/handover.hpp"

#include <cmath>
#include <filesystem>

#include "sim/core/engine.hpp"
#include "sim/core/error.hpp"
#include "sim/core/state_check.hpp"
#include "sim/core/walls.hpp"
#include "sim/io/checkpoint.hpp"
#include "sim/io/scene_file.hpp"

namespace granular::io {
namespace {

constexpr double kGeometryTolerance = 1e-9;  ///< relative, box edges and wall sites
constexpr double kOverlapTolerance = 1e-9;   ///< hard spheres, in sigma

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

}  // namespace

core::ParticleState handover_state(const core::Scene& target, const std::string& path) {
  if (!std::filesystem::exists(path))
    mismatch(path, "no such file (give the checkpoint.h5 of an earlier run; relative paths start "
                   "in the current directory)");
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
  if (!source.bounded() && ck.state.box.le_offset != 0.0)
    mismatch(path, "a Lees-Edwards state with image offset " +
                       core::format_value(ck.state.box.le_offset) +
                       " sigma cannot be carried over yet (the new run's offset starts at 0)");

  core::ParticleState s;
  s.time = 0.0;
  s.box.length = ck.state.box.length;
  s.box.shear_rate = target.shear_rate() * ut.time;
  s.box.bounded = target.bounded();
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
      double d = ck.state.box.wall_shift_x[w] + old[w].velocity_x * ck.state.time;
      d -= lx * std::floor(d / lx);
      if (d >= lx) d -= lx;
      s.box.wall_shift_x[w] = d;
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

  core::StateCheckOptions check;
  check.species_count = std::max<std::size_t>(1, target.particles.species.size());
  check.hard_spheres = target.engine == core::EngineKind::kEdmd;
  check.overlap_tolerance = kOverlapTolerance;
  try {
    core::check_state(s, check);
    if (check.hard_spheres) check_wall_overlaps(s, walls);
  } catch (const core::SimulationError& e) {
    throw core::SimulationError("initial.from '" + path + "': " + e.what());
  }
  return s;
}

}  // namespace granular::io
