#include "sim/core/packing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/core/interrupt.hpp"

namespace granular::core {
namespace {

/// A cell list over fixed and mobile spheres, rebuilt by counting sort. x and y are periodic,
/// z periodic unless the region is bounded (then the cells cover the gap and clamp).
class CellList {
 public:
  CellList(const Vec3& L, double width, bool periodic_z) : L_(L), periodic_z_(periodic_z) {
    for (int d = 0; d < 3; ++d) n_[d] = std::max(1, static_cast<int>(std::floor(L[d] / width)));
    start_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2] + 1, 0);
  }

  [[nodiscard]] int index(const Vec3& p, int d) const {
    const int c = static_cast<int>(std::floor((p[d] / L_[d] + 0.5) * n_[d]));
    return std::clamp(c, 0, n_[d] - 1);
  }

  void build(const std::vector<Vec3>& p) {
    cell_of_.resize(p.size());
    std::fill(start_.begin(), start_.end(), 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      cell_of_[i] = flat(index(p[i], 0), index(p[i], 1), index(p[i], 2));
      ++start_[static_cast<std::size_t>(cell_of_[i]) + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    members_.resize(p.size());
    std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < p.size(); ++i)
      members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of_[i])]++)] =
          static_cast<std::int32_t>(i);
  }

  /// Calls f(j) for every sphere in the cells around p: the 27 neighbours, each cell once (an
  /// axis of fewer than 3 cells contributes each of its cells once).
  template <class F>
  void for_neighbours(const Vec3& p, F&& f) const {
    std::array<std::array<int, 3>, 3> near{};
    std::array<int, 3> count{};
    for (int d = 0; d < 3; ++d) {
      const int c = index(p, d);
      const bool periodic = d < 2 || periodic_z_;
      count[d] = 0;
      if (periodic && n_[d] < 3) {
        for (int k = 0; k < n_[d]; ++k) near[d][count[d]++] = k;
      } else {
        for (int k = c - 1; k <= c + 1; ++k) {
          if (periodic) {
            near[d][count[d]++] = (k + n_[d]) % n_[d];
          } else if (k >= 0 && k < n_[d]) {
            near[d][count[d]++] = k;
          }
        }
      }
    }
    for (int a = 0; a < count[2]; ++a)
      for (int b = 0; b < count[1]; ++b)
        for (int e = 0; e < count[0]; ++e) {
          const auto c = static_cast<std::size_t>(flat(near[0][e], near[1][b], near[2][a]));
          for (auto k = start_[c]; k < start_[c + 1]; ++k)
            f(static_cast<std::size_t>(members_[static_cast<std::size_t>(k)]));
        }
  }

 private:
  [[nodiscard]] std::int32_t flat(int x, int y, int z) const { return x + n_[0] * (y + n_[1] * z); }

  Vec3 L_;
  bool periodic_z_;
  std::array<int, 3> n_{};
  std::vector<std::int32_t> start_, members_, cell_of_;
};

/// Minimum image of a separation of two points inside the box (|d| < L per axis).
inline void nearest(Vec3& d, const Vec3& L, int periodic_axes) {
  for (int a = 0; a < periodic_axes; ++a) {
    if (d[a] > 0.5 * L[a]) {
      d[a] -= L[a];
    } else if (d[a] < -0.5 * L[a]) {
      d[a] += L[a];
    }
  }
}

void wrap(Vec3& p, const Vec3& L, bool periodic_z) {
  for (int d = 0; d < (periodic_z ? 3 : 2); ++d) p[d] -= L[d] * std::floor(p[d] / L[d] + 0.5);
}

}  // namespace

std::vector<Vec3> random_sequential_positions(std::size_t n, const Vec3& L, std::mt19937_64& rng) {
  CellList cells(L, 1.0, true);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Vec3> out;
  out.reserve(n);
  // The cell list is rebuilt only as the placement grows (each rebuild is O(N)); candidates
  // placed since the last rebuild are checked directly.
  std::size_t indexed = 0;
  const std::size_t max_attempts = 1000 * n + 100000;
  std::size_t attempts = 0;
  while (out.size() < n) {
    if ((attempts & 0x3FF) == 0) throw_if_interrupted("the random placement of the initial state");
    if (++attempts > max_attempts)
      throw SceneError("particles.solid_fraction", "(random placement)",
                       "random sequential addition jammed after " + std::to_string(out.size()) +
                           " of " + std::to_string(n) +
                           " particles; use initial.placement = \"random_dense\"");
    const Vec3 p(u(rng) * L[0], u(rng) * L[1], u(rng) * L[2]);
    auto overlaps = [&](std::size_t j) {
      Vec3 d = out[j] - p;
      for (int a = 0; a < 3; ++a) d[a] -= L[a] * std::round(d[a] / L[a]);
      return d.squaredNorm() < 1.0;
    };
    bool ok = true;
    for (std::size_t j = indexed; j < out.size() && ok; ++j) ok = !overlaps(j);
    if (ok && indexed > 0)
      cells.for_neighbours(p, [&](std::size_t j) { ok = ok && !overlaps(j); });
    if (!ok) continue;
    out.push_back(p);
    if (out.size() - indexed >= std::max<std::size_t>(64, indexed / 8)) {
      cells.build(out);
      indexed = out.size();
    }
  }
  return out;
}

std::vector<Vec3> random_dense_positions(std::size_t n, const PackingRegion& region,
                                         std::mt19937_64& rng, const DensePackingOptions& opt,
                                         DensePackingReport* report) {
  const Vec3& L = region.length;
  const bool bounded = region.bounded();
  const double eps = opt.inflation;
  if (!(eps > 0.0 && eps < 0.1))
    throw SimulationError("random_dense_positions: inflation must lie in (0, 0.1)");
  // Grain centres (mobile) first, then the wall particles (fixed).
  std::vector<Vec3> p;
  std::vector<double> radius;  // half diameter of each sphere (grains 1/2)
  p.reserve(n);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  double z_lo = -0.5 * L[2], z_hi = 0.5 * L[2];  // centre range of the grains' backstops
  if (bounded) {
    z_lo = region.walls->front().backstop_contact_z();
    z_hi = region.walls->back().backstop_contact_z();
    if (!(z_hi > z_lo)) throw SimulationError("random_dense_positions: the gap holds no grain");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double z = bounded ? z_lo + (u(rng) + 0.5) * (z_hi - z_lo) : u(rng) * L[2];
    const double x = u(rng) * L[0], y = u(rng) * L[1];
    p.emplace_back(x, y, z);
  }
  radius.assign(n, 0.5);
  if (bounded)
    for (const Wall& w : *region.walls)
      for (const Vec3& s : w.sites) {
        p.push_back(s);
        radius.push_back(0.5 * w.diameter);
      }
  CellList cells(L, 1.0 + eps, !bounded);
  const int periodic_axes = bounded ? 2 : 3;

  // FIRE with the standard parameters; unit masses, unit stiffness.
  constexpr int kMinPositive = 5;
  constexpr double kIncrease = 1.1, kDecrease = 0.5, kAlpha0 = 0.1, kAlphaShrink = 0.99;
  constexpr double kDtMax = 0.2, kMaxStep = 0.1;  // time step cap; largest move per step [sigma]
  double dt = 0.05, alpha = kAlpha0;
  int positive = 0;
  std::vector<Vec3> v(n, Vec3::Zero()), f(n, Vec3::Zero());
  double worst = 0.0;  // largest overlap of the inflated spheres in the last force evaluation
  auto forces = [&] {
    cells.build(p);
    worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 fi = Vec3::Zero();
      const Vec3 pi = p[i];
      cells.for_neighbours(pi, [&](std::size_t j) {
        if (j == i) return;
        Vec3 d = pi - p[j];
        nearest(d, L, periodic_axes);
        const double c = 0.5 + radius[j] + eps;  // every contact inflated by eps
        const double r2 = d.squaredNorm();
        if (r2 >= c * c) return;
        const double r = std::sqrt(r2);
        worst = std::max(worst, c - r);
        if (r > 1e-12) fi += (c - r) / r * d;
      });
      if (bounded) {
        const double lo = z_lo + eps, hi = z_hi - eps;
        if (pi[2] < lo) {
          fi[2] += lo - pi[2];
          worst = std::max(worst, lo - pi[2]);
        }
        if (pi[2] > hi) {
          fi[2] -= pi[2] - hi;
          worst = std::max(worst, pi[2] - hi);
        }
      }
      f[i] = fi;
    }
  };
  forces();
  std::int64_t step = 0;
  // Done when no real pair is closer than 1 + eps/2: the inflated overlap is below eps/2.
  while (worst > 0.5 * eps) {
    if (step >= opt.max_steps) {
      const double phi = static_cast<double>(n) * kPi / 6.0 / L.prod();
      throw SimulationError(
          "the random dense packing did not clear its overlaps in " + std::to_string(step) +
          " quench steps (the worst pair still falls short of the clearance " +
          std::to_string(0.5 * eps) + " sigma by " + std::to_string(worst - 0.5 * eps) +
          " sigma; the grains alone fill phi = " + std::to_string(phi) +
          "): the solid fraction is above what a random packing reaches (about 0.64)");
    }
    if ((step & 0xFF) == 0) throw_if_interrupted("the random dense packing of the initial state");
    ++step;
    // FIRE mixing and step control (on the velocities of the half step).
    double power = 0.0, vv = 0.0, ff = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      power += f[i].dot(v[i]);
      vv += v[i].squaredNorm();
      ff += f[i].squaredNorm();
    }
    if (power > 0.0) {
      const double mix = ff > 0.0 ? alpha * std::sqrt(vv / ff) : 0.0;
      for (std::size_t i = 0; i < n; ++i) v[i] = (1.0 - alpha) * v[i] + mix * f[i];
      if (++positive > kMinPositive) {
        dt = std::min(dt * kIncrease, kDtMax);
        alpha *= kAlphaShrink;
      }
    } else {
      for (auto& vi : v) vi.setZero();
      dt *= kDecrease;
      alpha = kAlpha0;
      positive = 0;
    }
    // Semi-implicit Euler (the MD integrator FIRE is usually run with), moves capped.
    for (std::size_t i = 0; i < n; ++i) {
      v[i] += dt * f[i];
      Vec3 dx = dt * v[i];
      const double len = dx.norm();
      if (len > kMaxStep) dx *= kMaxStep / len;
      p[i] += dx;
      wrap(p[i], L, !bounded);
      if (bounded) p[i][2] = std::clamp(p[i][2], -0.5 * L[2], 0.5 * L[2]);
    }
    forces();
  }
  if (report != nullptr) {
    // Exact clearances over all neighbours (the loop above sees only pairs in contact).
    cells.build(p);
    double dmin = std::numeric_limits<double>::infinity(), wmin = dmin;
    for (std::size_t i = 0; i < n; ++i) {
      cells.for_neighbours(p[i], [&](std::size_t j) {
        if (j == i) return;
        Vec3 d = p[i] - p[j];
        for (int a = 0; a < (bounded ? 2 : 3); ++a) d[a] -= L[a] * std::round(d[a] / L[a]);
        if (j < n) {
          dmin = std::min(dmin, d.norm());
        } else {
          wmin = std::min(wmin, d.norm() - 0.5 - radius[j]);
        }
      });
      if (bounded) wmin = std::min({wmin, p[i][2] - z_lo, z_hi - p[i][2]});
    }
    report->steps = step;
    report->min_distance = dmin;
    report->min_wall_clearance = bounded ? wmin : 0.0;
  }
  p.resize(n);
  return p;
}

}  // namespace granular::core
