#include "sim/dem/initial_state.hpp"

#include <algorithm>
#include <array>
#include <string>
#include <tuple>
#include <cmath>
#include <numeric>
#include <random>

#include "sim/core/engine.hpp"
#include "sim/core/error.hpp"
#include "sim/core/walls.hpp"
#include "sim/core/lattice.hpp"
#include "sim/core/packing.hpp"

namespace granular::dem {
namespace {

using core::Vec3;

/// A spatially coherent order (cache locality of the force loop).
void spatial_order(std::vector<Vec3>& x) {
  std::sort(x.begin(), x.end(), [](const Vec3& a, const Vec3& b) {
    return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]);
  });
}

std::vector<Vec3> fcc_subset(const core::Scene& scene, const Vec3& L, std::mt19937_64& rng) {
  const auto n = static_cast<std::size_t>(scene.particles.count);
  std::vector<Vec3> sites = core::fcc_positions(
      n, core::fcc_layout(scene.particles.count, scene.particles.box_aspect), L, rng);
  spatial_order(sites);
  return sites;
}

}  // namespace

core::ParticleState initial_state(const core::Scene& scene, std::uint64_t seed) {
  const core::UnitSystem u = core::reduced_units(scene);
  const Vec3 L = scene.box_lengths() / u.length;
  const auto n = static_cast<std::size_t>(scene.particles.count);
  std::mt19937_64 rng(seed);
  core::ParticleState s;
  s.box.length = L;
  s.box.shear_rate = scene.shear_rate() * u.time;
  s.box.le_offset = 0.0;
  // Between walls the grains fill the slab that keeps every centre clear of the wall particles
  // (contact distance plus their jitter towards the interior); the lattice has no melt stage
  // here (the DEM starts from it, or from a hard-sphere state with initial.from).
  std::vector<core::Wall> walls;
  Vec3 fill = L;
  if (const auto* w = std::get_if<core::Walls>(&scene.boundary)) {
    s.box.bounded = true;
    s.box.flow_offset = 0.5 * (w->top_velocity + w->bottom_velocity) * u.time / u.length;
    walls = core::make_walls(scene);
    fill[2] = L[2] - 2.0 * (0.5 * (1.0 + w->diameter / u.length) + w->jitter_z / u.length);
  }
  switch (scene.initial.placement) {
    case core::Placement::kFccMelt:
      if (s.box.bounded) {
        s.x = core::fcc_positions(n, core::fcc_layout(scene.particles.count, {fill[0], fill[1], fill[2]}),
                                  fill, rng);
        spatial_order(s.x);
      } else {
        s.x = fcc_subset(scene, L, rng);
      }
      break;
    case core::Placement::kRandomDense:
      s.x = core::random_dense_positions(n, {L, s.box.bounded ? &walls : nullptr}, rng);
      spatial_order(s.x);
      break;
    case core::Placement::kRandom:
      s.x = core::random_sequential_positions(n, fill, rng);
      break;
  }
  s.v.assign(n, Vec3::Zero());
  s.omega.assign(n, Vec3::Zero());
  s.image.assign(n, core::Int3::Zero());
  s.le_shift_x.assign(n, 0.0);
  s.species.assign(n, 0);
  const double gd = s.box.shear_rate;
  if (scene.initial.velocity == core::VelocityInit::kPaperShear) {
    std::uniform_real_distribution<double> uni(-0.5, 0.5);
    std::vector<double> r(n);
    for (auto& q : r) q = scene.initial.noise * gd * L[2] * uni(rng);
    const double mean = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i)
      s.v[i] = Vec3(s.box.flow_offset + gd * s.x[i][2] + r[i] - mean, 0.0, 0.0);
  } else {
    const double theta = scene.initial.temperature * u.time * u.time / (u.length * u.length);
    std::normal_distribution<double> g(0.0, std::sqrt(theta));
    Vec3 mean = Vec3::Zero();
    for (auto& v : s.v) {
      v = Vec3(g(rng), g(rng), g(rng));
      mean += v;
    }
    mean /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i)
      s.v[i] += -mean + Vec3(s.box.flow_offset + gd * s.x[i][2], 0.0, 0.0);
  }
  if (scene.initial.colouring == core::Colouring::kHalves && scene.particles.species.size() > 1)
    for (std::size_t i = 0; i < n; ++i) s.species[i] = s.x[i][2] > 0.0 ? 0 : 1;
  return s;
}

}  // namespace granular::dem
