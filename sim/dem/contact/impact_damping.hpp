#pragma once
/// @file impact_damping.hpp
/// Impact-velocity dependent damping coefficient of the nonlinear contact model.
#include <cmath>

namespace granular::dem::contact {

/// Two-term power law for the Hertz damping coefficient (paper, text before Table II and
/// Eq. 20), fixed per contact from the normal speed at first touch:
/// \f[ G_n(V) = a_1 (V/V_0)^{p_1} + a_2 (V/V_0)^{p_2} . \f]
/// Paper, 4.8 mm glass beads: a1 = 1.36 kg/s, p1 = 3/5, a2 = 0.063 kg/s, p2 = 2.8. The 48 mm
/// law (a1 = -52.4, a2 = 291.4 kg/s) has illegible exponents in the OCR, so callers supply
/// their own; a constant damping is a1 = G, p1 = 0, a2 = 0. Units of a1, a2: [mass/time];
/// V, V0: [length/time]. The result is clipped at 0 (a damping never injects energy).
struct PowerLawDamping {
  double a1 = 0.0;
  double p1 = 0.0;
  double a2 = 0.0;
  double p2 = 0.0;
  double v0 = 1.0;

  [[nodiscard]] double operator()(double v) const {
    const double s = std::abs(v) / v0;
    const double g = (a1 != 0.0 ? a1 * std::pow(s, p1) : 0.0) +
                     (a2 != 0.0 ? a2 * std::pow(s, p2) : 0.0);
    return g > 0.0 ? g : 0.0;
  }
};

}  // namespace granular::dem::contact
