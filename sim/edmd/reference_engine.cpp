#include "sim/edmd/reference_engine.hpp"

#include <algorithm>
#include <cmath>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/edmd/collision_rules.hpp"
#include "sim/edmd/prediction.hpp"

namespace granular::edmd {

ReferenceEngine::ReferenceEngine(const core::ParticleState& s, double shear_rate, double e,
                                 double mu, double beta0, double kappa)
    : s_(s), shear_rate_(shear_rate), e_(e), mu_(mu), beta0_(beta0), kappa_(kappa) {}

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

}  // namespace

ReferenceCollision ReferenceEngine::step() {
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
  const core::Vec3 k = dr.normalized();
  PairImpulse imp;
  if (!s_.omega.empty()) {
    imp = rough_collision(k, -dv, s_.omega[bi], s_.omega[bj], e_, mu_, beta0_, kappa_, 1.0);
    s_.omega[bi] += imp.dw;
    s_.omega[bj] += imp.dw;
  } else {
    imp = smooth_collision(k, -dv, e_);
  }
  s_.v[bi] += imp.dv_i;
  s_.v[bj] += imp.dv_j;
  return {s_.time, static_cast<std::int64_t>(bi), static_cast<std::int64_t>(bj)};
}

}  // namespace granular::edmd
