#pragma once
/// @file periodic_geometry.hpp
/// Minimum-image separation in a periodic box with Lees-Edwards images (used by the pair
/// observables). Convention (sim/core/scene.hpp, state.hpp): the image of the box displaced by
/// +Lz along the gradient z is shifted by +le_offset along the flow x.
#include <cmath>

#include "sim/core/state.hpp"
#include "sim/core/vec.hpp"

namespace granular::core::observables {

/// Shift d into [-L/2, L/2) by a multiple of L.
[[nodiscard]] inline double wrap_centred(double d, double length) {
  return d - length * std::floor(d / length + 0.5);
}

/// Minimum-image separation of dr = x_j - x_i under Lees-Edwards boundaries.
/// First the gradient image b = -round(dz / Lz) is chosen (dz += b Lz), which moves the x
/// component by b * le_offset (the image of j at z_j + b Lz sits at x_j + b le_offset); then x
/// and y are wrapped independently. Exact minimum image when every L >= 2 |result|, i.e. for any
/// pair closer than half the smallest box edge.
[[nodiscard]] inline Vec3 minimum_image(const Vec3& dr, const Box& box) {
  Vec3 r = dr;
  // Between walls z is not periodic.
  const double b = box.bounded ? 0.0 : -std::floor(r[kGradient] / box.length[kGradient] + 0.5);
  r[kGradient] += b * box.length[kGradient];
  r[kFlow] += b * box.le_offset;
  r[kFlow] = wrap_centred(r[kFlow], box.length[kFlow]);
  r[kVorticity] = wrap_centred(r[kVorticity], box.length[kVorticity]);
  return r;
}

/// The primary-box representative of a position: z is folded into [-Lz/2, Lz/2) by b periods
/// (which moves x by -b * le_offset, since the image displaced by +Lz is shifted by +le_offset),
/// then x and y are folded into [-L/2, L/2).
[[nodiscard]] inline Vec3 fold_into_box(const Vec3& p, const Box& box) {
  Vec3 q = p;
  const double b = box.bounded ? 0.0 : std::floor(q[kGradient] / box.length[kGradient] + 0.5);
  q[kGradient] -= b * box.length[kGradient];
  q[kFlow] -= b * box.le_offset;
  q[kFlow] = wrap_centred(q[kFlow], box.length[kFlow]);
  q[kVorticity] = wrap_centred(q[kVorticity], box.length[kVorticity]);
  return q;
}

}  // namespace granular::core::observables
