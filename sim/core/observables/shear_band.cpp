#include "sim/core/observables/shear_band.hpp"

#include <cmath>
#include <stdexcept>

namespace granular::core::observables {

std::optional<ShearBandOnset> shear_band_onset(std::span<const double> z,
                                               std::span<const Estimate> v, double z_wall,
                                               double v_wall, double v_other, double fraction) {
  if (z.size() != v.size()) throw std::invalid_argument("shear_band_onset: z and v differ in length");
  if (!(fraction > 0.0 && fraction < 1.0))
    throw std::invalid_argument("shear_band_onset: fraction must lie in (0, 1)");
  double z_prev = z_wall, u_prev = 0.0, e_prev = 0.0;
  const double du = v_other - v_wall;
  if (du == 0.0) return std::nullopt;
  for (std::size_t k = 0; k < z.size(); ++k) {
    if (!(z[k] > z_prev)) throw std::invalid_argument("shear_band_onset: layer centres must increase away from the wall");
    // Speed relative to the wall, as a fraction of the difference across the gap.
    const double u = (v[k].mean - v_wall) / du;
    const double e = std::abs(v[k].error / du);
    if (u >= fraction) {
      const double w = (fraction - u_prev) / (u - u_prev);
      const double slope = (u - u_prev) / (z[k] - z_prev);
      ShearBandOnset out;
      out.z = z_prev + w * (z[k] - z_prev);
      out.error = std::hypot((1.0 - w) * e_prev, w * e) / slope;
      out.layer = k;
      return out;
    }
    z_prev = z[k];
    u_prev = u;
    e_prev = e;
  }
  return std::nullopt;
}

}  // namespace granular::core::observables
