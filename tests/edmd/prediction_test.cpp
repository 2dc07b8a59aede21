// Tier T0 (unit): collision-time prediction, sim/edmd/prediction.hpp.
//
// Reference: an independent exact-arithmetic-grade solver. The contact polynomial
// g(t) = |r + v t + a t^2/2|^2 - sigma^2 is expanded in 50-digit binary floating point
// (boost::multiprecision::cpp_bin_float_50) from the double inputs, all its distinct real
// roots in (0, Cauchy bound] are isolated with a Sturm sequence and refined by bisection, and
// the first one with g' < 0 is the contact. It shares no code or method with the kernel
// (stationary-point splitting + TOMS 748 in double). Synthetic cases are built with a known
// contact time t_c (r0 = sigma n - v0 t_c - a t_c^2/2, THEORY §4.5 test i); a case counts
// only if the reference recovers t_c, which validates the reference itself.
//
// Error model used for every tolerance (forward error analysis of the kernel, see the
// prediction.hpp comment): r(t) is a sum of terms of size S = |r0| + |v0| t + |a| t^2/2, so
// double rounding perturbs g by dg ~ 12 eps sigma S (6 eps S in |r(t)|, times 2|r(t)| = 2
// sigma). That moves a simple root by dg/|g'| with g' = 2 sigma v_n (v_n = approach speed at
// contact), or by at most sqrt(2 dg/|g''|) close to tangency, and TOMS 748 stops at a bracket
// of 4 eps t. The tolerance is a safety factor 4 over this estimate:
//   tol = 16 eps t + 4 min(dg/|g'|, sqrt(2 dg/|g''|)).
// The largest observed err/tol ratio is printed by each test.
#include "sim/edmd/prediction.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_poly.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/multiprecision/cpp_bin_float.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "sim/core/constants.hpp"
#include "sim/core/vec.hpp"

namespace {

using granular::core::kNever;
using granular::core::Vec3;
using granular::edmd::contact_root_order;
using granular::edmd::contact_time;
using granular::edmd::quadratic_contact_time;
using granular::edmd::quartic_contact_time;
using Real = boost::multiprecision::cpp_bin_float_50;
using Poly = std::vector<Real>;  // coefficients, lowest degree first

constexpr double kEps = std::numeric_limits<double>::epsilon();

// ---------------------------------------------------------------- reference (50 digits)

Real dot(const Vec3& x, const Vec3& y) {
  return Real(x.x()) * y.x() + Real(x.y()) * y.y() + Real(x.z()) * y.z();
}

void trim(Poly& p) {
  while (!p.empty() && p.back() == 0) p.pop_back();
}

Real eval(const Poly& p, const Real& x) {
  Real s = 0;
  for (auto it = p.rbegin(); it != p.rend(); ++it) s = s * x + *it;
  return s;
}

Poly derivative(const Poly& p) {
  Poly d;
  for (std::size_t i = 1; i < p.size(); ++i) d.push_back(p[i] * static_cast<int>(i));
  trim(d);
  return d;
}

// Remainder of p / q (q non-empty).
Poly remainder(Poly p, const Poly& q) {
  while (p.size() >= q.size()) {
    const Real f = p.back() / q.back();
    const std::size_t shift = p.size() - q.size();
    for (std::size_t i = 0; i < q.size(); ++i) p[i + shift] -= f * q[i];
    p.pop_back();  // leading term cancels by construction
    trim(p);
  }
  return p;
}

int sign(const Real& x) { return (x > 0) - (x < 0); }

class Reference {
 public:
  Reference(const Vec3& r, const Vec3& v, const Vec3& a, double sigma) {
    g_ = {dot(r, r) - Real(sigma) * sigma, 2 * dot(r, v), dot(v, v) + dot(a, r), dot(a, v),
          dot(a, a) / 4};
    trim(g_);
    dg_ = derivative(g_);
    ddg_ = derivative(dg_);
  }

  // First approaching contact time (kNever if none), same contract as the kernels.
  [[nodiscard]] double contact() const {
    const Real g0 = eval(g_, 0);
    const Real h0 = eval(dg_, 0);
    if (g0 <= 0 && (h0 < 0 || (h0 == 0 && eval(ddg_, 0) < 0))) return 0.0;
    for (const Real& t : positive_roots(g_)) {
      if (eval(dg_, t) < 0) return static_cast<double>(t);
    }
    return kNever;
  }
  // Stationary points of g in (0, inf).
  [[nodiscard]] std::vector<Real> stationary_points() const { return positive_roots(dg_); }
  [[nodiscard]] double g(double t) const { return static_cast<double>(eval(g_, Real(t))); }
  [[nodiscard]] double dg(double t) const { return static_cast<double>(eval(dg_, Real(t))); }
  [[nodiscard]] double ddg(double t) const { return static_cast<double>(eval(ddg_, Real(t))); }

 private:
  // All distinct real roots of p in (0, B], ascending (B = Cauchy bound).
  static std::vector<Real> positive_roots(const Poly& p) {
    std::vector<Real> roots;
    if (p.size() < 2) return roots;
    std::vector<Poly> chain{p, derivative(p)};
    while (chain.back().size() > 1) {
      Poly rem = remainder(chain[chain.size() - 2], chain.back());
      if (rem.empty()) break;  // repeated roots: chain ends at the gcd, still counts distinct roots
      for (Real& c : rem) c = -c;
      chain.push_back(rem);
    }
    Real bound = 0;
    for (std::size_t i = 0; i + 1 < p.size(); ++i)
      bound = std::max(bound, Real(abs(p[i] / p.back())));
    bound += 1;
    const auto changes = [&](const Real& x) {
      int n = 0;
      int last = 0;
      for (const Poly& q : chain) {
        const int s = sign(eval(q, x));
        if (s != 0 && last != 0 && s != last) ++n;
        if (s != 0) last = s;
      }
      return n;
    };
    isolate(p, changes, Real(0), bound, changes(Real(0)), changes(bound), roots);
    return roots;
  }

  template <class Changes>
  static void isolate(const Poly& p, const Changes& changes, const Real& lo, const Real& hi,
                      int v_lo, int v_hi, std::vector<Real>& roots) {
    const int n = v_lo - v_hi;
    if (n <= 0) return;
    const Real width_floor = Real(1e-40) * std::max(Real(1), Real(abs(hi)));
    if (n == 1 || hi - lo < width_floor) {
      roots.push_back(refine(p, changes, lo, hi, v_lo));
      return;
    }
    const Real mid = (lo + hi) / 2;
    const int v_mid = changes(mid);
    isolate(p, changes, lo, mid, v_lo, v_mid, roots);
    isolate(p, changes, mid, hi, v_mid, v_hi, roots);
  }

  // Bisection of an interval (lo, hi] holding one distinct root, to relative width 1e-35.
  template <class Changes>
  static Real refine(const Poly& p, const Changes& changes, Real lo, Real hi, int v_lo) {
    int s_lo = sign(eval(p, lo));
    const bool sign_change = s_lo * sign(eval(p, hi)) < 0;
    for (int it = 0; it < 400 && hi - lo > Real(1e-35) * abs(hi); ++it) {
      const Real mid = (lo + hi) / 2;
      bool left;
      if (sign_change) {
        const int s = sign(eval(p, mid));
        if (s == 0) return mid;
        left = (s != s_lo);
      } else {
        left = (v_lo - changes(mid) >= 1);
      }
      if (left) {
        hi = mid;
      } else {
        lo = mid;
      }
    }
    return (lo + hi) / 2;
  }

  Poly g_, dg_, ddg_;
};

// ---------------------------------------------------------------- cases and error model

struct Case {
  Vec3 r, v, a;
  double sigma = 1.0;
  double t_c = 0.0;  // constructed contact time
};

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  Vec3 x;
  do {
    x = Vec3(n01(rng), n01(rng), n01(rng));
  } while (x.norm() < 1e-3);
  return x.normalized();
}

double log_uniform(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
  return std::exp(u(rng));
}

// A pair that touches at t_c with speed `speed`, normal approach fraction cos_approach
// (v_n = speed * cos_approach) and relative acceleration of magnitude accel_rel * speed / t_c.
Case constructed(std::mt19937_64& rng, double sigma, double t_c, double speed, double cos_approach,
                 double accel_rel) {
  const Vec3 n = random_unit(rng);
  Vec3 tangent = random_unit(rng);
  tangent = (tangent - tangent.dot(n) * n).normalized();
  const double sin_approach = std::sqrt(std::max(0.0, 1.0 - cos_approach * cos_approach));
  const Vec3 v_c = speed * (-cos_approach * n + sin_approach * tangent);
  const Vec3 a = (accel_rel * speed / t_c) * random_unit(rng);
  Case c;
  c.sigma = sigma;
  c.t_c = t_c;
  c.a = a;
  c.v = v_c - t_c * a;
  c.r = sigma * n - t_c * c.v - (0.5 * t_c * t_c) * a;
  return c;
}

double summand_scale(const Case& c, double t) {
  return c.r.norm() + c.v.norm() * t + 0.5 * c.a.norm() * t * t;
}

// Rounding perturbation of g(t) in double (see the header comment).
double gap_rounding(const Case& c, double t) {
  return 12.0 * kEps * c.sigma * (summand_scale(c, t) + c.sigma);
}

// Tolerance on a root t_ref of the reference (header comment).
double root_tolerance(const Case& c, const Reference& ref, double t_ref) {
  const double dg = gap_rounding(c, t_ref);
  const double slope = std::abs(ref.dg(t_ref));
  const double curv = std::abs(ref.ddg(t_ref));
  const double linear = slope > 0.0 ? dg / slope : kNever;
  const double tangent = curv > 0.0 ? std::sqrt(2.0 * dg / curv) : kNever;
  return 16.0 * kEps * t_ref + 4.0 * std::min(linear, tangent);
}

// A case is ill-posed in double if some stationary point of g up to `t_end` has |g| within
// the rounding perturbation: the pair grazes and "touch" versus "miss" is not determined.
bool ill_posed(const Case& c, const Reference& ref, double t_end) {
  for (const Real& tau : ref.stationary_points()) {
    const double t = static_cast<double>(tau);
    if (t > t_end) break;
    if (std::abs(ref.g(t)) <= 16.0 * gap_rounding(c, t)) return true;
  }
  return false;
}

// Running statistics of err/tol for the report line of each test.
struct Stats {
  int checked = 0;
  int skipped = 0;
  double worst_ratio = 0.0;
  void add(double err, double tol) {
    ++checked;
    worst_ratio = std::max(worst_ratio, err / tol);
  }
  void print(const char* name) const {
    std::printf("[%s] checked %d, skipped %d, max err/tol = %.3g\n", name, checked, skipped,
                worst_ratio);
  }
};

// Checks the quartic kernel (and, for a = 0, the quadratic one) on a case against the reference.
void expect_matches_reference(const Case& c, Stats& stats, const char* what) {
  const Reference ref(c.r, c.v, c.a, c.sigma);
  const double t_ref = ref.contact();
  const double t = quartic_contact_time(c.r, c.v, c.a, c.sigma);
  const double t_end = (t_ref < kNever) ? t_ref * (1.0 + 1e-3) + 1e-300 : kNever;
  if (ill_posed(c, ref, t_end)) {
    ++stats.skipped;
    return;
  }
  if (t_ref == kNever) {
    EXPECT_EQ(t, kNever) << what << ": reference finds no contact";
    stats.add(0.0, 1.0);
    return;
  }
  ASSERT_LT(t, kNever) << what << ": reference contact at " << t_ref;
  const double tol = root_tolerance(c, ref, t_ref);
  EXPECT_NEAR(t, t_ref, tol) << what << " sigma " << c.sigma << " t_c " << c.t_c;
  // The kernel must never report a receding pair (the same check in exact arithmetic).
  EXPECT_LT(ref.dg(t), 0.0) << what << " at t = " << t;
  stats.add(std::abs(t - t_ref), tol);
}

// ---------------------------------------------------------------- tests

TEST(RootOrder, FreePairsQuadraticWallPairsQuartic) {
  static_assert(contact_root_order(true) == 2);
  static_assert(contact_root_order(false) == 4);
  const Vec3 r(2.0, 0.1, 0.0), v(-1.0, 0.0, 0.0), g(0.0, 0.0, -1.0);
  EXPECT_EQ(contact_time<contact_root_order(true)>(r, v, g, 1.0),
            quadratic_contact_time(r, v, 1.0));
  EXPECT_EQ(contact_time<contact_root_order(false)>(r, v, g, 1.0),
            quartic_contact_time(r, v, g, 1.0));
}

TEST(ReferenceSolver, RecoversConstructedTimesAndAgreesWithGsl) {
  // Validates the test's own reference: on well-conditioned constructed cases it must return
  // the constructed t_c (to 1e-12 relative: t_c is exact up to the rounding of r0, relative
  // ~eps |v0|/v_n <= 1e-14 here) and the first approaching real root of GSL's companion-matrix
  // solver on the same coefficients rounded to double (to 1e-7 relative: the expanded double
  // coefficients alone perturb the root by ~eps (|r0| + |v0| t)^2/(sigma v_n) <~ 1e-12 here,
  // and the QR eigenvalue iteration adds a backward error of the same order; 1e-7 leaves a
  // wide margin while still rejecting a different root or a wrong root selection).
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u01;
  int recovered = 0;
  for (int i = 0; i < 200; ++i) {
    const Case c = constructed(rng, 1.0, log_uniform(rng, 0.1, 10.0), 1.0, 0.3 + 0.7 * u01(rng),
                               log_uniform(rng, 1e-3, 1.0));
    const Reference ref(c.r, c.v, c.a, c.sigma);
    const double t_ref = ref.contact();
    if (std::abs(t_ref - c.t_c) > 1e-12 * c.t_c) continue;  // earlier contact on a curved path
    ++recovered;
    const double coef[5] = {c.r.squaredNorm() - 1.0, 2.0 * c.r.dot(c.v),
                            c.v.squaredNorm() + c.a.dot(c.r), c.a.dot(c.v),
                            0.25 * c.a.squaredNorm()};
    double z[8];
    gsl_poly_complex_workspace* w = gsl_poly_complex_workspace_alloc(5);
    ASSERT_EQ(gsl_poly_complex_solve(coef, 5, w, z), GSL_SUCCESS);
    gsl_poly_complex_workspace_free(w);
    double t_gsl = kNever;
    for (int k = 0; k < 4; ++k) {
      const double re = z[2 * k], im = z[2 * k + 1];
      const double slope =
          4 * coef[4] * re * re * re + 3 * coef[3] * re * re + 2 * coef[2] * re + coef[1];
      if (std::abs(im) <= 1e-6 * std::abs(re) && re > 0.0 && slope < 0.0)
        t_gsl = std::min(t_gsl, re);
    }
    EXPECT_NEAR(t_gsl, t_ref, 1e-7 * t_ref);
  }
  // Most gently curved paths hit the sphere first at t_c; a handful of strongly curved ones
  // (accel_rel ~ 1) touch earlier. Requiring 150/200 keeps the check meaningful.
  EXPECT_GE(recovered, 150);
}

TEST(QuadraticContactTime, AnalyticHeadOnAndOblique) {
  // Head-on: r = 3 e_x, v = -2 e_x, sigma = 1: contact at (3 - 1)/2 = 1, exact in double.
  EXPECT_EQ(quadratic_contact_time(Vec3(3, 0, 0), Vec3(-2, 0, 0), 1.0), 1.0);
  // Impact parameter 0.6, sigma 1: contact after travelling 4 - sqrt(1 - 0.36) = 3.2 at speed
  // 0.5, t = 6.4. Rounding: a few ulp (relative 1e-15).
  EXPECT_NEAR(quadratic_contact_time(Vec3(4, 0.6, 0), Vec3(-0.5, 0, 0), 1.0), 6.4, 1e-14);
  // Receding, tangential (b = 0), at rest, and missing lines of flight never collide.
  EXPECT_EQ(quadratic_contact_time(Vec3(3, 0, 0), Vec3(2, 0, 0), 1.0), kNever);
  EXPECT_EQ(quadratic_contact_time(Vec3(3, 0, 0), Vec3(0, 1, 0), 1.0), kNever);
  EXPECT_EQ(quadratic_contact_time(Vec3(3, 0, 0), Vec3(0, 0, 0), 1.0), kNever);
  EXPECT_EQ(quadratic_contact_time(Vec3(4, 1.000001, 0), Vec3(-1, 0, 0), 1.0), kNever);
  EXPECT_NEAR(quadratic_contact_time(Vec3(4, 0.999999, 0), Vec3(-1, 0, 0), 1.0),
              4.0 - std::sqrt(1.0 - 0.999999 * 0.999999), 1e-11);  // graze: eps 4/v_n ~ 6e-13
}

TEST(QuadraticContactTime, TouchingOrOverlappingPairs) {
  const double s = 1.0;
  EXPECT_EQ(quadratic_contact_time(Vec3(s, 0, 0), Vec3(-1, 0.3, 0), s), 0.0);         // touching
  EXPECT_EQ(quadratic_contact_time(Vec3(0.999, 0, 0), Vec3(-1, 0.3, 0), s), 0.0);     // overlap
  EXPECT_EQ(quadratic_contact_time(Vec3(0.999, 0, 0), Vec3(1, 0.3, 0), s), kNever);   // separating
  EXPECT_EQ(quadratic_contact_time(Vec3(s, 0, 0), Vec3(1e-300, 0.3, 0), s), kNever);  // receding
}

TEST(QuadraticContactTime, RandomAgainstReferenceIncludingLongTimes) {
  // a = 0: the quartic kernel delegates to the quadratic one, and the reference is the same
  // 50-digit solver. t_c up to 1e6 sigma/|v| probes the discriminant's cancellation.
  std::mt19937_64 rng(7001);
  std::uniform_real_distribution<double> u01;
  Stats stats;
  for (int i = 0; i < 1500; ++i) {
    const double t_c = log_uniform(rng, 1e-6, 1e6);
    const double sigma = log_uniform(rng, 1e-3, 1e3);
    Case c = constructed(rng, sigma, t_c, sigma * log_uniform(rng, 0.01, 100.0) / 1.0,
                         0.05 + 0.95 * u01(rng), 0.0);
    c.a = Vec3::Zero();
    const Reference ref(c.r, c.v, c.a, c.sigma);
    const double t_ref = ref.contact();
    const double tol = root_tolerance(c, ref, t_ref);
    // Straight paths: the constructed contact is the first one; t_c itself is only known up
    // to the rounding of r0 = sigma n - t_c v, which the error model covers.
    ASSERT_NEAR(t_ref, c.t_c, tol);
    const double t = quadratic_contact_time(c.r, c.v, c.sigma);
    EXPECT_NEAR(t, t_ref, tol) << "t_c " << t_c << " sigma " << sigma;
    stats.add(std::abs(t - t_ref), tol);
  }
  stats.print("quadratic random");
}

TEST(QuarticContactTime, RandomConstructedCases) {
  // Well-conditioned cases: v_n >= 0.2 |v_c|, |a| t_c / |v_c| in [1e-3, 3], t_c in [1e-3, 1e3],
  // several length scales. On top of the error model, these must meet relative 1e-9 (the
  // error model predicts <~ 1e-13 for them).
  Stats stats;
  int earlier_contact = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937_64 rng(1000 + seed);
    std::uniform_real_distribution<double> u01;
    for (int i = 0; i < 250; ++i) {
      const double sigma = log_uniform(rng, 1e-3, 10.0);
      const Case c =
          constructed(rng, sigma, log_uniform(rng, 1e-3, 1e3), sigma * log_uniform(rng, 0.1, 10.0),
                      0.2 + 0.8 * u01(rng), log_uniform(rng, 1e-3, 3.0));
      const Reference ref(c.r, c.v, c.a, c.sigma);
      const double t_ref = ref.contact();
      expect_matches_reference(c, stats, "random");
      if (std::abs(t_ref - c.t_c) > 1e-9 * c.t_c) {
        ++earlier_contact;  // the curved path touched the sphere before t_c (compared above)
        continue;
      }
      EXPECT_NEAR(quartic_contact_time(c.r, c.v, c.a, c.sigma), t_ref, 1e-9 * t_ref);
    }
  }
  stats.print("quartic random");
  std::printf("[quartic random] %d paths touched before t_c\n", earlier_contact);
  EXPECT_GE(stats.checked, 1900);
}

TEST(QuarticContactTime, NearTangentGrazingCases) {
  // Approach fraction v_n/|v_c| from 1e-2 down to 1e-8 (discriminant -> 0). Down to ~1e-7 the
  // root is well-posed and must meet the error-model tolerance, which grows like 1/v_n and
  // reaches the sqrt(eps) regime at the bottom; cases within rounding of tangency are
  // ill-posed (touch or miss is not determined in double) and a finite answer is only
  // required to be a touching point (|g| at rounding level).
  Stats stats;
  std::mt19937_64 rng(424242);
  for (int i = 0; i < 600; ++i) {
    const double cos_approach = log_uniform(rng, 1e-8, 1e-2);
    const Case c = constructed(rng, 1.0, log_uniform(rng, 0.1, 100.0), 1.0, cos_approach,
                               log_uniform(rng, 1e-4, 0.3));
    const Reference ref(c.r, c.v, c.a, c.sigma);
    const double t_ref = ref.contact();
    const double t_end = (t_ref < kNever) ? t_ref * (1.0 + 1e-3) : kNever;
    if (ill_posed(c, ref, t_end)) {
      const double t = quartic_contact_time(c.r, c.v, c.a, c.sigma);
      if (t < kNever) {
        // Within rounding of a graze: the returned point must still be a touching point
        // (|g| within the rounding perturbation) at which the pair does not recede by more
        // than rounding allows.
        EXPECT_LE(std::abs(ref.g(t)), 64.0 * gap_rounding(c, t));
      }
      ++stats.skipped;
      continue;
    }
    expect_matches_reference(c, stats, "grazing");
  }
  stats.print("quartic grazing");
  // Ill-posed means sigma^2 cos^2 <~ 200 eps sigma S, i.e. cos_approach <~ 3e-6 for S <~ 200:
  // about 2.5 of the 6 sampled decades. Require that well over half are checked.
  EXPECT_GE(stats.checked, 360);
}

TEST(QuarticContactTime, TinyAccelerationContinuityWithQuadratic) {
  // |a| t_c/|v| from 1e-16 to 1e-3. (i) Against the reference with the error-model tolerance.
  // (ii) Against quadratic_contact_time(r, v) with a dropped: the physical difference is
  // |a| t^2 |cos|/(2 v_n) <= (a_rel/2)(|v|/v_n) t <= 2.5 a_rel t for v_n >= 0.2 |v|, so for
  // a_rel <= 1e-13 the two must agree to 1e-12 relative (rounding adds ~1e-15).
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u01;
  Stats stats;
  for (int i = 0; i < 600; ++i) {
    const double a_rel = log_uniform(rng, 1e-16, 1e-3);
    const Case c =
        constructed(rng, 1.0, log_uniform(rng, 0.01, 100.0), 1.0, 0.2 + 0.8 * u01(rng), a_rel);
    expect_matches_reference(c, stats, "tiny a");
    const double t4 = quartic_contact_time(c.r, c.v, c.a, c.sigma);
    const double t2 = quadratic_contact_time(c.r, c.v, c.sigma);
    if (a_rel <= 1e-13) {
      EXPECT_NEAR(t4, t2, 1e-12 * t2) << "a_rel " << a_rel;
    }
    EXPECT_NEAR(t4, t2, 2.5 * a_rel * t2 + 1e-12 * t2) << "a_rel " << a_rel;
  }
  // a = 0 exactly takes the quadratic path bit for bit.
  const Vec3 r(2.5, -0.3, 0.2), v(-1.1, 0.05, 0.0);
  EXPECT_EQ(quartic_contact_time(r, v, Vec3::Zero(), 1.0), quadratic_contact_time(r, v, 1.0));
  stats.print("quartic tiny a");
}

TEST(QuarticContactTime, LongTimes) {
  // t_c from 1e3 to 1e6 (sigma/|v| units), with and without appreciable acceleration.
  std::mt19937_64 rng(31337);
  std::uniform_real_distribution<double> u01;
  Stats stats;
  for (int i = 0; i < 600; ++i) {
    const Case c = constructed(rng, 1.0, log_uniform(rng, 1e3, 1e6), 1.0, 0.2 + 0.8 * u01(rng),
                               log_uniform(rng, 1e-9, 2.0));
    expect_matches_reference(c, stats, "long");
  }
  stats.print("quartic long times");
  EXPECT_GE(stats.checked, 550);
}

TEST(QuarticContactTime, RecedingPairs) {
  // If r.v > 0, a.r >= 0 and a.v >= 0, every coefficient of h(t) = r(t).r'(t) is >= 0 with the
  // constant one > 0, so the pair recedes for ever: kNever exactly.
  std::mt19937_64 rng(5150);
  int n = 0;
  while (n < 300) {
    const Vec3 r = (1.0 + 4.0 * std::uniform_real_distribution<double>()(rng)) * random_unit(rng);
    const Vec3 v = random_unit(rng);
    const Vec3 a = log_uniform(rng, 1e-12, 10.0) * random_unit(rng);
    if (!(r.dot(v) > 0 && a.dot(r) >= 0 && a.dot(v) >= 0)) continue;
    ++n;
    EXPECT_EQ(quartic_contact_time(r, v, a, 1.0), kNever);
  }
  // General receding starts (r.v > 0): under acceleration some come back. Even cases: random
  // receding states (mostly no contact). Odd cases: constructed contacts on strongly curved
  // paths (|a| t_c/|v_c| in [2, 20]) whose start at t = 0 is receding, i.e. returning pairs.
  // Both against the reference, which decides whether and when.
  Stats stats;
  int returning = 0;
  std::uniform_real_distribution<double> u01;
  for (int i = 0; i < 600; ++i) {
    Case c;
    if (i % 2 == 0) {
      c.sigma = 1.0;
      c.r = (1.0 + 3.0 * u01(rng)) * random_unit(rng);
      c.v = random_unit(rng);
      if (c.r.dot(c.v) < 0) c.v = -c.v;
      c.a = log_uniform(rng, 1e-3, 10.0) * random_unit(rng);
    } else {
      do {
        c = constructed(rng, 1.0, log_uniform(rng, 0.1, 10.0), 1.0, 0.2 + 0.8 * u01(rng),
                        log_uniform(rng, 2.0, 20.0));
      } while (!(c.r.dot(c.v) > 0.0 && c.r.norm() > c.sigma));
    }
    const Reference ref(c.r, c.v, c.a, c.sigma);
    if (ref.contact() < kNever) ++returning;
    expect_matches_reference(c, stats, "receding start");
  }
  stats.print("quartic receding starts");
  EXPECT_GE(returning, 250);  // the sample must exercise the return branch (300 constructed)
}

TEST(QuarticContactTime, PairsStartingInContact) {
  const Vec3 g(0.0, 0.0, -1.0);
  const Vec3 up(0.0, 0.0, 1.0);
  // Touching or slightly overlapping and approaching: contact now.
  EXPECT_EQ(quartic_contact_time(up, Vec3(0.2, 0, -0.5), g, 1.0), 0.0);
  EXPECT_EQ(quartic_contact_time((1.0 - 1e-12) * up, Vec3(0.2, 0, -0.5), g, 1.0), 0.0);
  // At rest on top of a wall particle (h(0) = 0) and pulled down by gravity: contact now.
  EXPECT_EQ(quartic_contact_time(up, Vec3::Zero(), g, 1.0), 0.0);
  // Bouncing vertically on top of a wall particle: r(t) = (1 - d + u t - t^2/2) e_z, starting
  // with overlap d >= 0 (a post-collision state) and receding at speed u, returns to sigma = 1
  // at t = u + sqrt(u^2 - 2 d) (exact ballistics; u^2 > 2 d here). The kernel must skip the
  // exit root near t = 0. Tolerance: the error model with S = |r| + u t + t^2/2 and
  // g' = 2 u at contact, 16 eps t + 4 * 12 eps (S + 1)/(2 u).
  for (const double u : {1e-6, 1e-3, 0.37, 1.0, 25.0}) {
    for (const double overlap : {0.0, 1e-15, 1e-13}) {
      const double t = quartic_contact_time((1.0 - overlap) * up, u * up, g, 1.0);
      const double t_exact = u + std::sqrt(u * u - 2.0 * overlap);
      const double s = 1.0 + u * t_exact + 0.5 * t_exact * t_exact;
      EXPECT_NEAR(t, t_exact, 16 * kEps * t_exact + 24.0 * kEps * (s + 1.0) / u)
          << "u " << u << " overlap " << overlap;
    }
  }
  // Random post-collision states (touching, receding, pulled back) against the reference.
  std::mt19937_64 rng(8086);
  Stats stats;
  for (int i = 0; i < 400; ++i) {
    Case c;
    c.sigma = 1.0;
    const Vec3 n = random_unit(rng);
    c.r = (1.0 - 1e-14 * std::uniform_real_distribution<double>()(rng)) * n;
    c.v = random_unit(rng);
    if (c.v.dot(n) < 0) c.v -= 2.0 * c.v.dot(n) * n;  // make it recede
    c.a = log_uniform(rng, 0.1, 10.0) * random_unit(rng);
    expect_matches_reference(c, stats, "starting in contact");
  }
  stats.print("quartic starting in contact");
}

}  // namespace
