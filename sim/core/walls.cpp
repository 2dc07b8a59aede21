#include "sim/core/walls.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "sim/core/constants.hpp"
#include "sim/core/engine.hpp"

namespace granular::core {

double Wall::wall_volume() const {
  return static_cast<double>(sites.size()) * kPi * diameter * diameter * diameter / 12.0;
}

Wall make_wall(const WallSpec& spec, double lx, double ly, double lz, int side, double velocity_x) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("wall: " + what);
  };
  require(lx > 0.0 && ly > 0.0 && lz > 0.0 && std::isfinite(lx * ly * lz),
          "the box edges must be positive and finite");
  require(side == -1 || side == 1, "side must be -1 (bottom) or +1 (top)");
  require(spec.diameter > 0.0 && std::isfinite(spec.diameter), "diameter must be positive");
  require(spec.spacing > 0.0 && std::isfinite(spec.spacing), "spacing must be positive");
  require(spec.jitter_xy >= 0.0 && spec.jitter_z >= 0.0 && std::isfinite(spec.jitter_xy) &&
              std::isfinite(spec.jitter_z),
          "jitters must be >= 0 and finite");
  require(2.0 * spec.jitter_xy < spec.spacing,
          "jitter_xy must be below half the spacing (sites would cross)");
  require(std::isfinite(velocity_x), "the wall speed must be finite");
  Wall w;
  w.side = side;
  w.plane_z = 0.5 * side * lz;
  w.velocity_x = velocity_x;
  w.diameter = spec.diameter;
  const auto nx = std::max<long>(1, std::lround(lx / spec.spacing));
  const auto ny = std::max<long>(1, std::lround(ly / spec.spacing));
  const double ax = lx / static_cast<double>(nx), ay = ly / static_cast<double>(ny);
  // One stream per wall: the two walls of a scene differ for the same seed.
  std::mt19937_64 rng(spec.seed * 2 + (side > 0 ? 1 : 0));
  std::uniform_real_distribution<double> u(-1.0, 1.0), up(0.0, 1.0);
  w.sites.reserve(static_cast<std::size_t>(nx * ny));
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) {
      double x = -0.5 * lx + (static_cast<double>(i) + 0.5) * ax + spec.jitter_xy * u(rng);
      double y = -0.5 * ly + (static_cast<double>(j) + 0.5) * ay + spec.jitter_xy * u(rng);
      const double z = w.plane_z - side * spec.jitter_z * up(rng);
      x -= lx * std::floor(x / lx + 0.5);
      y -= ly * std::floor(y / ly + 0.5);
      w.sites.emplace_back(x, y, z);
    }
  return w;
}

std::vector<Wall> make_walls(const Scene& scene) {
  const auto* w = std::get_if<Walls>(&scene.boundary);
  if (w == nullptr) return {};
  const UnitSystem u = reduced_units(scene);
  const Vec3 L = scene.box_lengths() / u.length;
  WallSpec spec;
  spec.diameter = w->diameter / u.length;
  spec.spacing = w->spacing / u.length;
  spec.jitter_xy = w->jitter_xy / u.length;
  spec.jitter_z = w->jitter_z / u.length;
  spec.seed = scene.seed;
  const double to_reduced = u.time / u.length;
  std::vector<Wall> walls;
  walls.push_back(make_wall(spec, L[0], L[1], L[2], -1, w->bottom_velocity * to_reduced));
  walls.push_back(make_wall(spec, L[0], L[1], L[2], +1, w->top_velocity * to_reduced));
  return walls;
}

LoadedWall loaded_wall(const Scene& scene) {
  const auto* w = std::get_if<Walls>(&scene.boundary);
  if (w == nullptr || !w->top_loaded()) return {};
  const UnitSystem u = reduced_units(scene);
  const double g = scene.gravity().norm() * u.time * u.time / u.length;
  LoadedWall r;
  r.mass = w->top_mass / u.mass;
  r.load = w->top_load_weights != 0.0
               ? w->top_load_weights * static_cast<double>(scene.particles.count) * g
               : w->top_load * u.time * u.time / (u.mass * u.length);
  r.spring_constant = w->spring_constant * u.time * u.time / u.mass;
  r.motor_speed = w->top_velocity * u.time / u.length;
  return r;
}

double spring_stress_rate(const Scene& scene) {
  const LoadedWall w = loaded_wall(scene);
  const Vec3 L = scene.box_lengths() / reduced_units(scene).length;
  return w.spring_constant * w.motor_speed * kPi / (6.0 * L[0] * L[1]);
}

double bounded_solid_fraction(std::size_t n, const std::vector<Wall>& walls, const Vec3& L) {
  double v = static_cast<double>(n) * kPi / 6.0;
  for (const auto& w : walls) v += w.wall_volume();
  return v / L.prod();
}

}  // namespace granular::core
