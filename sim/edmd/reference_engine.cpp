#include "sim/edmd/reference_engine.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/edmd/collision_rules.hpp"
#include "sim/edmd/prediction.hpp"
#include "sim/edmd/wall_collision.hpp"

namespace granular::edmd {

ReferenceEngine::ReferenceEngine(const core::ParticleState& s, double shear_rate, double e,
                                 double mu, double beta0, double kappa)
    : s_(s), shear_rate_(shear_rate), e_(e), mu_(mu), beta0_(beta0), kappa_(kappa) {}

ReferenceEngine::ReferenceEngine(const core::ParticleState& s, ReferenceBounds bounds, double e,
                                 double mu, double beta0, double kappa)
    : s_(s),
      bounded_(true),
      bounds_(std::move(bounds)),
      e_(e),
      mu_(mu),
      beta0_(beta0),
      kappa_(kappa) {
  // Walls displaced at t = 0 (a run from another run's state): move their sites once.
  for (std::size_t w = 0; w < bounds_.walls.size() && w < 2; ++w)
    for (auto& site : bounds_.walls[w].sites) site[0] += s_.box.wall_shift_x[w];
}

namespace {

/// Lees-Edwards minimum image (independent of the engine's code on purpose).
void reference_min_image(const core::Box& box, double shear_rate, double offset, core::Vec3& dr,
                         core::Vec3& dv) {
  const core::Vec3& L = box.length;
  const double shifts = std::round(dr[2] / L[2]);
  dr[2] -= shifts * L[2];
  dr[0] -= shifts * offset;
  dv[0] -= shifts * shear_rate * L[2];
  dr[0] -= L[0] * std::round(dr[0] / L[0]);
  dr[1] -= L[1] * std::round(dr[1] / L[1]);
}

/// Minimum image along x and y only (bounded mode: z is not periodic).
void xy_min_image(const core::Vec3& L, core::Vec3& dr) {
  dr[0] -= L[0] * std::round(dr[0] / L[0]);
  dr[1] -= L[1] * std::round(dr[1] / L[1]);
}

}  // namespace

void ReferenceEngine::collide_pair(std::size_t i, std::size_t j, const core::Vec3& k,
                                   const core::Vec3& dv) {
  PairImpulse imp;
  if (!s_.omega.empty()) {
    imp = rough_collision(k, -dv, s_.omega[i], s_.omega[j], e_, mu_, beta0_, kappa_, 1.0);
    s_.omega[i] += imp.dw;
    s_.omega[j] += imp.dw;
  } else {
    imp = smooth_collision(k, -dv, e_);
  }
  s_.v[i] += imp.dv_i;
  s_.v[j] += imp.dv_j;
}

ReferenceCollision ReferenceEngine::step_bounded() {
  const std::size_t n = s_.size();
  const core::Vec3 L = s_.box.length;
  const core::Vec3 g = bounds_.gravity;
  const double g_norm = g.norm();
  double w_max = 0.0;
  for (const auto& w : bounds_.walls) w_max = std::max(w_max, std::abs(w.velocity_x));
  // Minimum images along x and y are exact within a horizon in which no pair (particle with
  // particle or with a wall particle) moves by L/2 - sigma_c relative to the other (see step()).
  double reach = 0.5 * std::min(L[0], L[1]) - 1.0;
  for (const auto& w : bounds_.walls)
    reach = std::min(reach, 0.5 * std::min(L[0], L[1]) - 0.5 * (1.0 + w.diameter));
  if (!(reach > 0.0)) throw core::SimulationError("reference engine: box too small for walls");
  double best = core::kNever;
  ReferenceCollision ev{0.0, -1, -1};
  for (int round = 0;; ++round) {
    if (round > 1000000) throw core::SimulationError("reference engine: no collision ahead");
    double v_max = 0.0;
    for (const auto& v : s_.v) v_max = std::max(v_max, v.norm());
    const double v_rel = 2.0 * v_max + 2.0 * w_max;
    const double d = 0.9 * reach;
    double horizon = core::kNever;
    if (g_norm > 0.0) {
      horizon = (-v_rel + std::sqrt(v_rel * v_rel + 2.0 * g_norm * d)) / g_norm;
    } else if (v_rel > 0.0) {
      horizon = d / v_rel;
    }
    best = core::kNever;
    const double t0 = s_.time;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        core::Vec3 dr = s_.x[j] - s_.x[i];
        xy_min_image(L, dr);
        const double t = quadratic_contact_time(dr, s_.v[j] - s_.v[i], 1.0);
        if (t < best) {
          best = t;
          ev = {0.0, static_cast<std::int64_t>(i), static_cast<std::int64_t>(j)};
        }
      }
      for (std::size_t w = 0; w < bounds_.walls.size(); ++w) {
        const core::Wall& wall = bounds_.walls[w];
        const core::Vec3 vw(wall.velocity_x, 0.0, 0.0);
        const double sigma_c = 0.5 * (1.0 + wall.diameter);
        for (std::size_t k = 0; k < wall.sites.size(); ++k) {
          core::Vec3 dr = s_.x[i] - (wall.sites[k] + vw * t0);
          xy_min_image(L, dr);
          const core::Vec3 dv = s_.v[i] - vw;
          // Only contacts within the horizon are accepted: skip a site out of reach (exact).
          if (dr.norm() - sigma_c > dv.norm() * horizon + 0.5 * g_norm * horizon * horizon)
            continue;
          const double t = quartic_contact_time(dr, dv, g, sigma_c);
          if (t < best) {
            best = t;
            ev = {0.0, static_cast<std::int64_t>(i), -1, static_cast<int>(w),
                  static_cast<std::int64_t>(k)};
          }
        }
        const double side = wall.side;
        const double t = plane_contact_time(side * (wall.backstop_contact_z() - s_.x[i][2]),
                                            -side * s_.v[i][2], -0.5 * side * g[2]);
        if (t < best) {
          best = t;
          ev = {0.0, static_cast<std::int64_t>(i), -1, static_cast<int>(w), -1};
        }
      }
    }
    if (best <= horizon) break;
    if (!std::isfinite(horizon))
      throw core::SimulationError("reference engine: no collision ahead");
    for (std::size_t i = 0; i < n; ++i) {
      s_.x[i] += s_.v[i] * horizon + (0.5 * horizon * horizon) * g;
      s_.v[i] += g * horizon;
    }
    s_.time += horizon;
  }
  for (std::size_t i = 0; i < n; ++i) {
    s_.x[i] += s_.v[i] * best + (0.5 * best * best) * g;
    s_.v[i] += g * best;
  }
  s_.time += best;
  ev.t = s_.time;
  const auto i = static_cast<std::size_t>(ev.i);
  if (ev.j >= 0) {  // two free particles: the same rules as in step()
    const auto j = static_cast<std::size_t>(ev.j);
    core::Vec3 dr = s_.x[j] - s_.x[i];
    xy_min_image(L, dr);
    collide_pair(i, j, dr.normalized(), s_.v[j] - s_.v[i]);
  } else {
    const core::Wall& wall = bounds_.walls[static_cast<std::size_t>(ev.wall)];
    const core::Vec3 vw(wall.velocity_x, 0.0, 0.0);
    core::Vec3 k(0.0, 0.0, static_cast<double>(wall.side));  // the backstop's normal
    if (ev.site >= 0) {
      core::Vec3 dr = (wall.sites[static_cast<std::size_t>(ev.site)] + vw * s_.time) - s_.x[i];
      xy_min_image(L, dr);
      k = dr.normalized();
    }
    const bool rough = !s_.omega.empty();
    const core::Vec3 w = rough ? s_.omega[i] : core::Vec3::Zero();
    const WallCollisionResult r = wall_collision(k, s_.v[i], w, vw, e_, rough ? mu_ : 0.0,
                                                 rough ? beta0_ : -1.0, kappa_, 1.0);
    s_.v[i] += r.dv;
    if (rough) s_.omega[i] += r.domega;
  }
  return ev;
}

ReferenceCollision ReferenceEngine::step() {
  if (bounded_) return step_bounded();
  const std::size_t n = s_.size();
  const double lx = s_.box.length[0];
  auto offset_at = [&](double t) {
    double d = std::fmod(shear_rate_ * s_.box.length[2] * t, lx);
    return d < 0 ? d + lx : d;
  };
  // Only minimum images are tested, which is exact within a horizon: any other image of a pair
  // is at least L/2 away per axis, and cannot close to contact (distance 1) before the pair's
  // relative displacement reaches L/2 - 1. Beyond the horizon (dilute gases, long free paths)
  // everybody streams to it and the search starts again.
  const double l_min = s_.box.length.minCoeff();
  double best = core::kNever;
  std::size_t bi = 0, bj = 0;
  for (int round = 0;; ++round) {
    if (round > 1000000) throw core::SimulationError("reference engine: no collision ahead");
    double v_max = 0.0;
    for (const auto& v : s_.v) v_max = std::max(v_max, v.norm());
    const double v_rel = 2.0 * v_max + std::abs(shear_rate_) * s_.box.length[2];
    const double horizon = v_rel > 0.0 ? 0.9 * (0.5 * l_min - 1.0) / v_rel : core::kNever;
    const double off = offset_at(s_.time);
    best = core::kNever;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        core::Vec3 dr = s_.x[j] - s_.x[i];
        core::Vec3 dv = s_.v[j] - s_.v[i];
        reference_min_image(s_.box, shear_rate_, off, dr, dv);
        const double t = quadratic_contact_time(dr, dv, 1.0);
        if (t < best) {
          best = t;
          bi = i;
          bj = j;
        }
      }
    }
    if (best <= horizon) break;
    if (!std::isfinite(horizon))
      throw core::SimulationError("reference engine: no collision ahead");
    for (std::size_t i = 0; i < n; ++i) s_.x[i] += s_.v[i] * horizon;
    s_.time += horizon;
  }
  // Stream everybody (positions are not wrapped; minimum images take care of periodicity).
  for (std::size_t i = 0; i < n; ++i) s_.x[i] += s_.v[i] * best;
  s_.time += best;
  core::Vec3 dr = s_.x[bj] - s_.x[bi];
  core::Vec3 dv = s_.v[bj] - s_.v[bi];
  reference_min_image(s_.box, shear_rate_, offset_at(s_.time), dr, dv);
  collide_pair(bi, bj, dr.normalized(), dv);
  return {s_.time, static_cast<std::int64_t>(bi), static_cast<std::int64_t>(bj)};
}

}  // namespace granular::edmd
