#include "sim/core/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"

namespace granular::core {
namespace {

/// Nearest-neighbour distance of a face-centred lattice with lattice constants a.
double nearest_neighbour(Vec3 a) {
  std::sort(a.begin(), a.end());
  return std::min(0.5 * std::hypot(a[0], a[1]), a[0]);
}

}  // namespace

FccLayout fcc_layout(std::int64_t n, const std::array<double, 3>& asp) {
  // With box edges L_d = c asp_d the lattice constants are a_d = c r_d, r_d = asp_d/n_d; the
  // nearest-neighbour distance of the (orthorhombic) face-centred lattice is
  // c min(sqrt(r_0^2 + r_1^2)/2, r_0) with r sorted ascending. Touching at sigma = 1 fixes c, and
  // phi_max = N pi / (6 c^3 prod asp).
  const double scale = std::cbrt(static_cast<double>(n) / (4.0 * asp[0] * asp[1] * asp[2]));
  FccLayout best;
  Int3 base;
  for (int d = 0; d < 3; ++d) base[d] = std::max(1, static_cast<int>(std::floor(scale * asp[d])));
  for (int i = 0; i <= 2; ++i)
    for (int j = 0; j <= 2; ++j)
      for (int k = 0; k <= 2; ++k) {
        const Int3 c(base[0] + i, base[1] + j, base[2] + k);
        if (4LL * c[0] * c[1] * c[2] < n) continue;
        const double cmin = 1.0 / nearest_neighbour({asp[0] / c[0], asp[1] / c[1], asp[2] / c[2]});
        const double phi = static_cast<double>(n) * kPi /
                           (6.0 * cmin * cmin * cmin * asp[0] * asp[1] * asp[2]);
        if (phi > best.max_solid_fraction) {
          best.max_solid_fraction = phi;
          best.cells = c;
        }
      }
  return best;
}

std::vector<Vec3> fcc_positions(std::size_t n, const FccLayout& layout, const Vec3& L,
                                std::mt19937_64& rng) {
  const Int3& c = layout.cells;
  const Vec3 a(L[0] / c[0], L[1] / c[1], L[2] / c[2]);
  if (nearest_neighbour(a) < 1.0 - 1e-12)
    throw SceneError("particles.solid_fraction", "(too dense)",
                     "FCC sites would overlap: at most " +
                         std::to_string(layout.max_solid_fraction) + " for this N and aspect");
  static constexpr double kBasis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::vector<Vec3> sites;
  sites.reserve(4 * static_cast<std::size_t>(c.prod()));
  for (int iz = 0; iz < c[2]; ++iz)
    for (int iy = 0; iy < c[1]; ++iy)
      for (int ix = 0; ix < c[0]; ++ix)
        for (const auto& b : kBasis)
          sites.emplace_back((ix + b[0] + 0.25) * a[0] - 0.5 * L[0],
                             (iy + b[1] + 0.25) * a[1] - 0.5 * L[1],
                             (iz + b[2] + 0.25) * a[2] - 0.5 * L[2]);
  std::shuffle(sites.begin(), sites.end(), rng);
  sites.resize(n);
  return sites;
}

}  // namespace granular::core
