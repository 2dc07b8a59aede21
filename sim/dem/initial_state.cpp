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
#include "sim/core/interrupt.hpp"
#include "sim/core/lattice.hpp"

namespace granular::dem {
namespace {

using core::Vec3;

std::vector<Vec3> fcc_subset(const core::Scene& scene, const Vec3& L, std::mt19937_64& rng) {
  const auto n = static_cast<std::size_t>(scene.particles.count);
  std::vector<Vec3> sites = core::fcc_positions(
      n, core::fcc_layout(scene.particles.count, scene.particles.box_aspect), L, rng);
  // Keep a spatially coherent order (cache locality of the force loop).
  std::sort(sites.begin(), sites.end(), [](const Vec3& a, const Vec3& b) {
    return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]);
  });
  return sites;
}

std::vector<Vec3> random_placement(std::size_t n, const Vec3& L, std::mt19937_64& rng) {
  // Random sequential addition with a cell grid of unit cells.
  std::array<int, 3> nc{};
  for (int d = 0; d < 3; ++d) nc[d] = std::max(1, static_cast<int>(std::floor(L[d])));
  std::vector<std::vector<std::int32_t>> grid(static_cast<std::size_t>(nc[0]) * nc[1] * nc[2]);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Vec3> out;
  out.reserve(n);
  auto cell = [&](const Vec3& p, int d) {
    int c = static_cast<int>(std::floor((p[d] / L[d] + 0.5) * nc[d]));
    return std::clamp(c, 0, nc[d] - 1);
  };
  const std::size_t max_attempts = 1000 * n + 100000;
  std::size_t attempts = 0;
  while (out.size() < n) {
    if ((attempts & 0x3FF) == 0) core::throw_if_interrupted("the random placement of the initial state");
    if (++attempts > max_attempts)
      throw core::SceneError("particles.solid_fraction", "(random placement)",
                             "random sequential addition jammed; use initial.placement = "
                             "\"fcc_melt\"");
    const Vec3 p(u(rng) * L[0], u(rng) * L[1], u(rng) * L[2]);
    bool ok = true;
    const int cx = cell(p, 0), cy = cell(p, 1), cz = cell(p, 2);
    for (int dz = -1; dz <= 1 && ok; ++dz)
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1 && ok; ++dx) {
          const int gx = (cx + dx + nc[0]) % nc[0], gy = (cy + dy + nc[1]) % nc[1],
                    gz = (cz + dz + nc[2]) % nc[2];
          for (auto q : grid[static_cast<std::size_t>(gx + nc[0] * (gy + nc[1] * gz))]) {
            Vec3 d = out[static_cast<std::size_t>(q)] - p;
            for (int a = 0; a < 3; ++a) d[a] -= L[a] * std::round(d[a] / L[a]);
            if (d.squaredNorm() < 1.0) {
              ok = false;
              break;
            }
          }
        }
    if (!ok) continue;
    grid[static_cast<std::size_t>(cx + nc[0] * (cy + nc[1] * cz))].push_back(
        static_cast<std::int32_t>(out.size()));
    out.push_back(p);
  }
  return out;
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
  s.x = scene.initial.placement == core::Placement::kFccMelt ? fcc_subset(scene, L, rng)
                                                             : random_placement(n, L, rng);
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
    for (std::size_t i = 0; i < n; ++i) s.v[i] = Vec3(gd * s.x[i][2] + r[i] - mean, 0.0, 0.0);
  } else {
    const double theta = scene.initial.temperature * u.time * u.time / (u.length * u.length);
    std::normal_distribution<double> g(0.0, std::sqrt(theta));
    Vec3 mean = Vec3::Zero();
    for (auto& v : s.v) {
      v = Vec3(g(rng), g(rng), g(rng));
      mean += v;
    }
    mean /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) s.v[i] += -mean + Vec3(gd * s.x[i][2], 0.0, 0.0);
  }
  if (scene.initial.colouring == core::Colouring::kHalves && scene.particles.species.size() > 1)
    for (std::size_t i = 0; i < n; ++i) s.species[i] = s.x[i][2] > 0.0 ? 0 : 1;
  return s;
}

}  // namespace granular::dem
