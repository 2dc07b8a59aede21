#pragma once
/// @file prediction.hpp
/// Collision-time prediction for a pair of hard spheres in free flight (pure kernels).
///
/// A pair has relative position r, relative velocity v and constant relative acceleration a
/// (particle i minus particle j), so that its separation is
/// \f[ \mathbf r(t) = \mathbf r + \mathbf v t + \tfrac12 \mathbf a t^2 . \f]
/// Contact happens at the smallest t >= 0 with |r(t)| = sigma at which the pair approaches,
/// d/dt |r(t)|^2 < 0 (paper Eqs. 8-10, Zamankhan et al., PRE 66, 021303, 2002; SPEC §1).
/// sigma is the contact distance: the diameter for two equal spheres, (sigma + sigma_w)/2 for a
/// sphere of diameter sigma against a wall particle of diameter sigma_w.
///
/// Root order (STYLE §7.4): every free particle feels the same uniform body force, so for two
/// free particles a = 0 and the contact condition is a quadratic in t, with or without gravity.
/// A free particle against a fixed (or infinitely massive, prescribed-velocity) wall particle
/// has a = g != 0 under gravity and needs the quartic. contact_root_order() states this at
/// compile time and contact_time<Order>() dispatches on it.
///
/// Units: any consistent set (e.g. reduced sigma = m = 1 or SI); times come out in the unit of
/// |r|/|v|. Both kernels are allocation-free; for finite input they do not throw
/// (every TOMS 748 call gets a verified sign-changing bracket).
#include <algorithm>
#include <array>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstdint>
#include <utility>

#include "sim/core/constants.hpp"
#include "sim/core/vec.hpp"

namespace granular::edmd {

/// Degree of the contact polynomial |r(t)|^2 - sigma^2 of a pair.
/// @param same_acceleration true when both partners have the same acceleration (two free
///        particles in a uniform field, or no field at all): the relative motion is straight,
///        degree 2. false for a free particle against a wall particle that does not accelerate
///        (fixed, or infinitely massive and driven at constant velocity) in a field: degree 4.
[[nodiscard]] constexpr int contact_root_order(bool same_acceleration) {
  return same_acceleration ? 2 : 4;
}

/// Contact time of a pair in straight relative motion (a = 0); the engine's hot path.
///
/// Solves \f$ v^2 t^2 + 2 b t + c = 0 \f$ with \f$ b = \mathbf r\cdot\mathbf v \f$ and
/// \f$ c = r^2 - \sigma^2 \f$ for its smaller root in the cancellation-free form
/// \f[ t = \frac{c}{-b + \sqrt{b^2 - v^2 c}} \f]
/// (Allen & Tildesley, Computer Simulation of Liquids, 1987, §3.7; THEORY §4.5). The
/// discriminant is evaluated through Lagrange's identity,
/// \f$ b^2 - v^2 c = v^2\sigma^2 - |\mathbf r\times\mathbf v|^2 \f$, which is exact in real
/// arithmetic but keeps its rounding error at O(eps |r| |v|^2 sigma) instead of
/// O(eps r^2 v^2): at |r| = 1e6 sigma the naive form loses ~12 digits of the discriminant and
/// ~1e-10 relative in t, the identity keeps t to ~eps |v|/v_n (tests/edmd/prediction_test.cpp).
///
/// @param r     relative position r_i - r_j at t = 0 (length).
/// @param v     relative velocity v_i - v_j (length/time).
/// @param sigma contact distance (length), > 0.
/// @return the contact time (time units) in [0, inf); 0 if the pair already touches or
///         overlaps (c <= 0) and approaches (b < 0); core::kNever if b >= 0 (receding or at
///         rest) or the line of flight misses the sphere (negative discriminant).
[[nodiscard]] inline double quadratic_contact_time(const core::Vec3& r, const core::Vec3& v,
                                                   double sigma) noexcept {
  const double b = r.dot(v);
  if (b >= 0.0) return core::kNever;
  const double c = r.squaredNorm() - sigma * sigma;
  if (c <= 0.0) return 0.0;
  const double disc = v.squaredNorm() * (sigma * sigma) - r.cross(v).squaredNorm();
  if (disc < 0.0) return core::kNever;
  return c / (std::sqrt(disc) - b);
}

namespace detail {

/// Iteration cap of one bracketed TOMS 748 solve (it normally needs 6-15 evaluations).
inline constexpr std::uintmax_t kRootMaxIter = 200;
/// Cap on the doublings that bracket the last stationary point (2^2200 exceeds the double
/// range, so the cap is only reached for non-finite input).
inline constexpr int kMaxBracketDoublings = 2200;

/// Bits to which stationary points of the gap are solved (see quartic_contact_time()).
inline constexpr unsigned kStationaryBits = 40;

/// TOMS 748 (Alefeld, Potra & Shi 1995, via Boost.Math) on a bracket with f(lo), f(hi) of
/// strictly opposite signs (or one of them zero); returns the final bracket, of relative width
/// max(2^(1-bits), 4 eps).
template <class F>
[[nodiscard]] std::pair<double, double> bracket_root(F f, double lo, double hi, double f_lo,
                                                     double f_hi, unsigned bits = 53) {
  std::uintmax_t iterations = kRootMaxIter;
  return boost::math::tools::toms748_solve(
      f, lo, hi, f_lo, f_hi, boost::math::tools::eps_tolerance<double>(bits), iterations);
}

}  // namespace detail

/// Contact time of a pair with constant relative acceleration (paper Eqs. 8-10).
///
/// The gap function and its half-derivative are
/// \f[ g(t) = |\mathbf r(t)|^2 - \sigma^2 = \tfrac{a^2}{4} t^4 + (\mathbf a\cdot\mathbf v) t^3
///     + (v^2 + \mathbf a\cdot\mathbf r) t^2 + 2 (\mathbf r\cdot\mathbf v) t + r^2 - \sigma^2,
/// \f]
/// \f[ h(t) = \tfrac12 g'(t) = \mathbf r(t)\cdot\dot{\mathbf r}(t), \qquad
///     h'(t) = |\dot{\mathbf r}(t)|^2 + \mathbf r(t)\cdot\mathbf a
///           = \tfrac32 a^2 t^2 + 3 (\mathbf a\cdot\mathbf v) t + v^2 + \mathbf a\cdot\mathbf r .
/// \f]
/// Method (replaces the paper's closed-form Ferrari solution, Table I): the roots of the
/// quadratic h' split [0, inf) into intervals on which h is monotone, so each holds at most
/// one sign change of h, i.e. one stationary point tau of g (at most three in all). g is
/// monotone between consecutive stationary points, so the contact is the single root on the
/// first stretch where g falls from > 0 to <= 0. That root is bracketed and solved with
/// TOMS 748 (Alefeld, Potra & Shi 1995; Boost.Math) to a relative width of 4 eps. The
/// stationary points need not be computed when the sign of g at the ends of their h-bracket
/// already isolates the root; otherwise they are solved with TOMS 748 to 40 bits, enough to
/// decide the sign of g there. After the last stationary point g increases
/// to +inf, so no contact can follow. g and h are evaluated from the trajectory itself,
/// not from the expanded coefficients, so the rounding error of g stays O(eps sigma S) with
/// S = |r| + |v| t + |a| t^2/2; the root error is then O(eps S / v_n) for approach speed v_n at
/// contact, i.e. relative O(eps |v|/v_n) even for t ~ 1e6 sigma/|v|. Near tangency (v_n -> 0)
/// the root is intrinsically ill-conditioned and the error grows to O(sqrt(eps sigma S))/|v|.
///
/// Guarantees: the returned t has h(t) < 0 as evaluated in double (the pair approaches); a
/// root whose computed h is not negative (a numerically exact graze) is skipped as a miss.
/// For a = 0 exactly this is quadratic_contact_time(); as |a| -> 0 the result converges to it
/// (first stationary point -> time of closest approach of the straight line).
///
/// @param r     relative position r_i - r_j at t = 0 (length).
/// @param v     relative velocity (length/time).
/// @param a     relative acceleration a_i - a_j (length/time^2), e.g. g for a free particle
///              against a wall particle; any magnitude, including 0.
/// @param sigma contact distance (length), > 0.
/// @return contact time in [0, inf): 0 if the pair touches or overlaps (g(0) <= 0) and
///         approaches (h(0) < 0, or h(0) = 0 with h'(0) < 0, i.e. at rest in contact and
///         pushed together); otherwise the first root with h < 0, which may follow a phase
///         of receding (a particle bouncing on a wall particle under gravity);
///         core::kNever if there is none.
[[nodiscard]] inline double quartic_contact_time(const core::Vec3& r, const core::Vec3& v,
                                                 const core::Vec3& a, double sigma) {
  const double a2 = a.squaredNorm();
  if (a2 == 0.0) return quadratic_contact_time(r, v, sigma);
  const double sigma2 = sigma * sigma;
  const auto position = [&](double t) -> core::Vec3 { return r + t * (v + (0.5 * t) * a); };
  const auto gap = [&](double t) { return position(t).squaredNorm() - sigma2; };
  const auto rate = [&](double t) { return position(t).dot(v + t * a); };

  const double g0 = r.squaredNorm() - sigma2;
  const double h0 = r.dot(v);
  const double hp0 = v.squaredNorm() + a.dot(r);
  if (g0 <= 0.0 && (h0 < 0.0 || (h0 == 0.0 && hp0 < 0.0))) return 0.0;

  // Knots: 0 and the positive roots of h'(t) = q2 t^2 + q1 t + q0 (q2 > 0), ascending.
  std::array<double, 3> knot{0.0, 0.0, 0.0};
  int n_knot = 1;
  {
    const double q2 = 1.5 * a2;
    const double q1 = 3.0 * a.dot(v);
    const double disc = q1 * q1 - 4.0 * q2 * hp0;
    if (disc >= 0.0) {
      const double q = -0.5 * (q1 + std::copysign(std::sqrt(disc), q1));
      double x1 = q / q2;
      double x2 = (q != 0.0) ? hp0 / q : x1;
      if (x1 > x2) std::swap(x1, x2);
      if (x1 > 0.0) knot[n_knot++] = x1;
      if (x2 > knot[n_knot - 1]) knot[n_knot++] = x2;
    }
  }

  // Contact root in [lo, hi] given g(lo) > 0 >= g(hi) and a single root there; accept the
  // bracket end at which the pair approaches (a root whose computed h is not negative is a
  // numerically exact graze and counts as a miss).
  const auto entry_in = [&](double lo, double g_lo, double hi, double g_hi) {
    const auto [t_lo, t_hi] = detail::bracket_root(gap, lo, hi, g_lo, g_hi);
    if (rate(t_lo) < 0.0) return t_lo;
    if (rate(t_hi) < 0.0) return t_hi;
    return core::kNever;
  };
  // Stationary point of g in the h-bracket [lo, hi]. Its value is only needed to decide a
  // sign, and g is flat there: a relative error d in tau changes g by ~|v|^2 (d tau)^2, far
  // below the rounding of g for d = 2^-39 and |v| tau < 1e8 sigma.
  const auto stationary = [&](double lo, double hi, double h_lo, double h_hi) {
    const auto [t_lo, t_hi] =
        detail::bracket_root(rate, lo, hi, h_lo, h_hi, detail::kStationaryBits);
    return 0.5 * (t_lo + t_hi);
  };

  // Walk the sign changes of h (the stationary points tau of g) in increasing order. Invariant:
  // g(seg_lo) = g_seg and h has one sign on [seg_lo, tau] for the next tau. Each h-bracket
  // [lo, hi] holds one tau; g is monotone on [seg_lo, tau] and, reversed, on [tau, hi], so a
  // sign change of g between seg_lo (or lo) and hi isolates a single root without computing
  // tau; tau itself is only solved for when that test is inconclusive.
  double seg_lo = 0.0;
  double g_seg = g0;
  for (int i = 0; i < n_knot; ++i) {
    double lo = knot[i];
    double h_lo = (i == 0) ? h0 : rate(lo);
    double hi = 0.0;
    double h_hi = 0.0;
    if (i + 1 < n_knot) {
      hi = knot[i + 1];
      h_hi = rate(hi);
      if (!((h_lo < 0.0 && h_hi > 0.0) || (h_lo > 0.0 && h_hi < 0.0))) continue;
    } else {
      // Beyond the last knot h increases to +inf: bracket its sign change by doubling steps,
      // starting from a Taylor estimate (Newton, then quadratic, then cubic term).
      if (!(h_lo < 0.0)) break;
      const core::Vec3 u = v + lo * a;
      const double hp = u.squaredNorm() + position(lo).dot(a);
      const double hpp = 3.0 * a.dot(u);
      double step = hp > 0.0    ? -h_lo / hp
                    : hpp > 0.0 ? std::sqrt(-2.0 * h_lo / hpp)
                                : std::cbrt(-2.0 * h_lo / a2);
      bool bracketed = false;
      for (int k = 0; k < detail::kMaxBracketDoublings; ++k) {
        hi = lo + step;
        h_hi = rate(hi);
        if (h_hi >= 0.0 && hi > lo) {
          bracketed = true;
          break;
        }
        if (!(h_hi <= 0.0) || !std::isfinite(hi)) return core::kNever;  // non-finite input
        if (hi > lo) {
          lo = hi;
          h_lo = h_hi;
        }
        step *= 2.0;
      }
      if (!bracketed) return core::kNever;
    }
    const double g_hi = gap(hi);
    if (h_lo < 0.0) {
      // tau is a minimum of g: g falls on [seg_lo, tau] and rises on [tau, hi].
      if (g_seg > 0.0) {
        double t = core::kNever;
        if (g_hi < 0.0) {
          t = entry_in(seg_lo, g_seg, hi, g_hi);  // g(tau) <= g(hi) < 0: one root, before tau
        } else {
          // Probe the secant estimate of tau first (g < 0 there is as good as at tau).
          const double probe = lo + (hi - lo) * (h_lo / (h_lo - h_hi));
          const double g_probe = gap(probe);
          if (g_probe < 0.0) {
            t = entry_in(seg_lo, g_seg, probe, g_probe);
          } else {
            const double tau = stationary(lo, hi, h_lo, h_hi);
            const double g_tau = gap(tau);
            if (g_tau < 0.0) t = entry_in(seg_lo, g_seg, tau, g_tau);
          }
        }
        if (t < core::kNever) return t;
      }
    } else if (g_hi <= 0.0) {
      // tau is a maximum of g: g rises on [seg_lo, tau] and falls on [tau, hi] to g(hi) <= 0.
      double t = core::kNever;
      if (g_seg > 0.0) {
        t = entry_in(seg_lo, g_seg, hi, g_hi);
      } else {
        const double g_lo = gap(lo);
        if (g_lo > 0.0) {
          t = entry_in(lo, g_lo, hi, g_hi);
        } else {
          const double tau = stationary(lo, hi, h_lo, h_hi);
          const double g_tau = gap(tau);
          if (g_tau > 0.0) t = entry_in(tau, g_tau, hi, g_hi);
        }
      }
      if (t < core::kNever) return t;
    }
    // g is monotone from hi to the next tau (hi lies between this tau and the next).
    seg_lo = hi;
    g_seg = g_hi;
  }
  return core::kNever;
}

/// Contact time with the polynomial degree fixed at compile time (Order = 2 or 4, from
/// contact_root_order()). Order 2 ignores a: the caller guarantees the partners have equal
/// accelerations, so no quartic code is instantiated for such pairs.
template <int Order>
[[nodiscard]] inline double contact_time(const core::Vec3& r, const core::Vec3& v,
                                         [[maybe_unused]] const core::Vec3& a, double sigma) {
  static_assert(Order == 2 || Order == 4, "contact polynomials have degree 2 or 4");
  if constexpr (Order == 2) {
    return quadratic_contact_time(r, v, sigma);
  } else {
    return quartic_contact_time(r, v, a, sigma);
  }
}

/// Earliest t >= 0 at which the gap h(t) = h0 + b t + c t^2 to a plane closes while closing
/// (h' < 0); kNever if it does not. A particle on the plane (h0 <= 0 by rounding, just after a
/// bounce) that is leaving comes back at t = -b/c when the field pulls it towards the plane.
[[nodiscard]] inline double plane_contact_time(double h0, double b, double c) {
  if (h0 <= 0.0) {
    if (b < 0.0) return 0.0;
    return c < 0.0 ? -b / c : core::kNever;
  }
  double best = core::kNever;
  auto consider = [&](double t) {
    if (t >= 0.0 && b + 2.0 * c * t < 0.0) best = std::min(best, t);
  };
  if (c == 0.0) {
    if (b < 0.0) consider(-h0 / b);
    return best;
  }
  const double disc = b * b - 4.0 * c * h0;
  if (disc < 0.0) return best;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));  // cancellation-free roots
  if (q != 0.0) {
    consider(q / c);
    consider(h0 / q);
  }
  return best;
}


}  // namespace granular::edmd
