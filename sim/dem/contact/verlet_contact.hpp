#pragma once
/// @file verlet_contact.hpp
/// Sphere-sphere contacts for a velocity Verlet step, four at a time: the force loop's kernel.
///
/// The formulas are those of ContactModel::evaluate<SpringMode::kStep> (contact_model.hpp,
/// hertz.hpp, mindlin.hpp, viscous_coulomb.hpp), written once on an arithmetic type D: `double`
/// for one contact, or Lanes (four doubles, GCC's vector extension) for four. The compiler turns
/// Lanes into two SSE2 operations each on the baseline x86-64 target, and into one AVX
/// operation inside a function compiled for AVX2 (see the DEM engine's force loop). Each lane
/// does the same operations in the same order as the scalar form, without contraction into
/// fused multiply-adds, so one contact gives the same bits either way.
///
/// The branches of the pairwise formulas (a spring of zero length, gross sliding) are selects
/// here: all lanes compute both sides. In a sheared packing about half the contacts slide, so
/// the branch was not predictable anyway.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "sim/dem/contact/contact_model.hpp"

// Every function below that takes or returns Lanes is inlined into its caller (always_inline),
// so the calling convention of 32-byte vectors on targets without AVX, which GCC warns about,
// never applies.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace granular::dem::contact {

/// Four doubles, one contact each (GCC/Clang vector extension).
using Lanes = double __attribute__((vector_size(32)));
/// Their comparison masks (all bits set where true).
using LaneMask = std::int64_t __attribute__((vector_size(32)));

#define GRANULAR_LANE_INLINE [[nodiscard, gnu::always_inline]] inline
GRANULAR_LANE_INLINE double lane_sqrt(double x) { return std::sqrt(x); }
GRANULAR_LANE_INLINE Lanes lane_sqrt(Lanes x) {
  return Lanes{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
}
GRANULAR_LANE_INLINE double lane_select(bool c, double a, double b) { return c ? a : b; }
GRANULAR_LANE_INLINE Lanes lane_select(LaneMask c, Lanes a, Lanes b) { return c ? a : b; }
GRANULAR_LANE_INLINE bool lane_and_not(bool a, bool b) { return a && !b; }
GRANULAR_LANE_INLINE LaneMask lane_and_not(LaneMask a, LaneMask b) { return a & ~b; }
GRANULAR_LANE_INLINE bool lane_and(bool a, bool b) { return a && b; }
GRANULAR_LANE_INLINE LaneMask lane_and(LaneMask a, LaneMask b) { return a & b; }
#undef GRANULAR_LANE_INLINE

/// A normal law's force, stiffness dF_n/d delta and damping coefficient dF_n/d(delta_dot) at
/// overlap delta, normal speed vn and per-contact damping g, on D (see the laws in
/// contact_model.hpp; the same operations in the same order).
template <class D>
struct NormalTerms {
  D force, stiffness, damping;
};
template <class D>
[[nodiscard, gnu::always_inline]] inline NormalTerms<D> normal_terms(const LinearNormal& law,
                                                                     D delta, D vn, D g) {
  return {law.kn * delta + g * vn, D{} + law.kn, g};
}
template <class D>
[[nodiscard, gnu::always_inline]] inline NormalTerms<D> normal_terms(const HertzNormal& law,
                                                                     D delta, D vn, D g) {
  const D s = lane_sqrt(delta);
  return {law.kn * delta * s + g * vn, 1.5 * law.kn * s, g};
}
template <class D>
[[nodiscard, gnu::always_inline]] inline NormalTerms<D> normal_terms(
    const HertzRestitutionNormal& law, D delta, D vn, D g) {
  const D s = lane_sqrt(delta);
  const D q = lane_sqrt(s);  // delta^(1/4), as sqrt(sqrt(delta))
  return {law.kn * delta * q * q + g * q * vn, 1.5 * law.kn * s, g * q};
}

/// The inputs of a batch of contacts (one array per component; sphere diameter 1).
template <int W>
struct VerletIn {
  alignas(32) double dx[W], dy[W], dz[W];  ///< centre of j minus centre of i (image shift applied)
  alignas(32) double vx[W], vy[W], vz[W];  ///< v_i - v_j (streaming shift applied)
  alignas(32) double wx[W], wy[W], wz[W];  ///< omega_i + omega_j (models with spin)
  alignas(32) double sx[W], sy[W], sz[W];  ///< tangential spring at the previous step (springs)
  alignas(32) double g[W];                 ///< the contact's damping coefficient
};

/// What one step makes of them.
template <int W>
struct VerletOut {
  alignas(32) double delta[W];             ///< overlap 1 - |d|
  alignas(32) double vn[W];                ///< normal speed (a new contact's impact speed)
  alignas(32) double fx[W], fy[W], fz[W];  ///< force on j, F_n k - F_t (on i: the opposite)
  alignas(32) double tx[W], ty[W], tz[W];  ///< torque on each sphere, (1/2) k x F_t
  alignas(32) double nx[W], ny[W], nz[W];  ///< the spring after the step
};

namespace detail {
template <class D>
[[nodiscard, gnu::always_inline]] inline D load(const double* p) {
  if constexpr (std::is_same_v<D, double>) {
    return *p;
  } else {
    D v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
}
template <class D>
[[gnu::always_inline]] inline void store(double* p, D v) {
  if constexpr (std::is_same_v<D, double>) {
    *p = v;
  } else {
    std::memcpy(p, &v, sizeof v);
  }
}
}  // namespace detail

/// Contacts [k, k + width of D) of `in` over one step dt into `out`: the contact-point velocity
/// of paper Eq. 3, the normal law, the tangential law (Mindlin's spring turned into the tangent
/// plane and capped, with Luding's reset when sliding; or the viscous Coulomb force). Every lane
/// must touch (|d| < 1, d != 0).
template <class D, class Normal, class Tangential, int W>
[[gnu::always_inline]] inline void verlet_contacts(const ContactModel<Normal, Tangential>& model,
                                                   const VerletIn<W>& in, VerletOut<W>& out,
                                                   int k, double dt) {
  using detail::load;
  using detail::store;
  constexpr bool kSpin = Tangential::kNeedsSpin;
  const D dx = load<D>(in.dx + k), dy = load<D>(in.dy + k), dz = load<D>(in.dz + k);
  const D r = lane_sqrt(dx * dx + dy * dy + dz * dz);
  const D inv = 1.0 / r;
  const D kx = dx * inv, ky = dy * inv, kz = dz * inv;
  const D delta = 1.0 - r;
  // Contact-point velocity of i relative to j, V = (v_i - v_j) - (1/2) k x (omega_i + omega_j).
  D vx = load<D>(in.vx + k), vy = load<D>(in.vy + k), vz = load<D>(in.vz + k);
  if constexpr (kSpin) {
    const D wx = load<D>(in.wx + k), wy = load<D>(in.wy + k), wz = load<D>(in.wz + k);
    vx = vx - 0.5 * (ky * wz - kz * wy);
    vy = vy - 0.5 * (kz * wx - kx * wz);
    vz = vz - 0.5 * (kx * wy - ky * wx);
  }
  const D vn = kx * vx + ky * vy + kz * vz;
  const NormalTerms<D> nt = normal_terms(model.normal, delta, vn, load<D>(in.g + k));
  const D fn = nt.force;
  D ftx = D{}, fty = D{}, ftz = D{};
  const auto& tan = model.tangential;
  if constexpr (!std::is_same_v<Tangential, NoTangential>) {
    const D ux = vx - vn * kx, uy = vy - vn * ky, uz = vz - vn * kz;  // V_t
    const D zero{};
    const D cap = lane_select(fn > 0.0, tan.mu * fn, zero);
    D eta;
    if constexpr (std::is_same_v<Tangential, ViscousCoulomb>)
      eta = zero + tan.eta;
    else if constexpr (std::is_same_v<Tangential, ImpactViscousCoulomb>)
      eta = tan.ratio * nt.damping;
    else
      eta = tan.damping_ratio * nt.damping;
    D ex = zero, ey = zero, ez = zero, kt = zero;
    if constexpr (std::is_same_v<Tangential, MindlinSpring>) {
      kt = tan.kt_ratio * nt.stiffness;
      // The stored spring turned into the current tangent plane, its length kept (zero if it
      // was zero or lay along k).
      const D sx = load<D>(in.sx + k), sy = load<D>(in.sy + k), sz = load<D>(in.sz + k);
      const D len2 = sx * sx + sy * sy + sz * sz;
      const D along = sx * kx + sy * ky + sz * kz;
      const D px = sx - along * kx, py = sy - along * ky, pz = sz - along * kz;
      const D p2 = px * px + py * py + pz * pz;
      const auto turn = p2 != 0.0;
      const D keep = lane_select(turn, lane_sqrt(len2 / lane_select(turn, p2, zero + 1.0)), zero);
      ex = px * keep + ux * dt;
      ey = py * keep + uy * dt;
      ez = pz * keep + uz * dt;
      ftx = -kt * ex - eta * ux;
      fty = -kt * ey - eta * uy;
      ftz = -kt * ez - eta * uz;
    } else {
      ftx = -eta * ux;
      fty = -eta * uy;
      ftz = -eta * uz;
    }
    const D f2 = ftx * ftx + fty * fty + ftz * ftz;
    const auto slide = f2 > cap * cap;
    const D s = lane_select(slide, cap / lane_sqrt(lane_select(slide, f2, zero + 1.0)), zero + 1.0);
    ftx = lane_select(slide, ftx * s, ftx);
    fty = lane_select(slide, fty * s, fty);
    ftz = lane_select(slide, ftz * s, ftz);
    if constexpr (std::is_same_v<Tangential, MindlinSpring>) {
      // Gross sliding: the spring carries the Coulomb force, xi = -(F_t + eta V_t)/k_t.
      const auto elastic = kt > 0.0;
      const D kd = lane_select(elastic, kt, zero + 1.0);
      const auto reset = lane_and(slide, elastic);
      const auto clear = lane_and_not(slide, elastic);
      ex = lane_select(reset, -(ftx + eta * ux) / kd, lane_select(clear, zero, ex));
      ey = lane_select(reset, -(fty + eta * uy) / kd, lane_select(clear, zero, ey));
      ez = lane_select(reset, -(ftz + eta * uz) / kd, lane_select(clear, zero, ez));
      store(out.nx + k, ex);
      store(out.ny + k, ey);
      store(out.nz + k, ez);
    }
  }
  store(out.delta + k, delta);
  store(out.vn + k, vn);
  store(out.fx + k, fn * kx - ftx);
  store(out.fy + k, fn * ky - fty);
  store(out.fz + k, fn * kz - ftz);
  if constexpr (kSpin) {
    store(out.tx + k, 0.5 * (ky * ftz - kz * fty));
    store(out.ty + k, 0.5 * (kz * ftx - kx * ftz));
    store(out.tz + k, 0.5 * (kx * fty - ky * ftx));
  }
}

/// Contacts [0, count) of `in` (count a multiple of 4; pad with touching dummies), four at a
/// time, on the compilation's baseline target (SSE2 on x86-64).
template <class Model, int W>
void verlet_lanes_portable(const Model& model, const VerletIn<W>& in, VerletOut<W>& out,
                           int count, double dt) {
  for (int k = 0; k < count; k += 4) verlet_contacts<Lanes>(model, in, out, k, dt);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
/// The same compiled for AVX2 (without FMA: the same roundings). Only on CPUs with AVX2
/// (verlet_lanes_avx2_available()).
template <class Model, int W>
__attribute__((target("avx2"))) void verlet_lanes_avx2(const Model& model, const VerletIn<W>& in,
                                                       VerletOut<W>& out, int count, double dt) {
  for (int k = 0; k < count; k += 4) verlet_contacts<Lanes>(model, in, out, k, dt);
}
[[nodiscard]] inline bool verlet_lanes_avx2_available() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}
#else
template <class Model, int W>
void verlet_lanes_avx2(const Model& model, const VerletIn<W>& in, VerletOut<W>& out, int count,
                       double dt) {
  verlet_lanes_portable(model, in, out, count, dt);
}
[[nodiscard]] inline bool verlet_lanes_avx2_available() { return false; }
#endif

}  // namespace granular::dem::contact

#pragma GCC diagnostic pop
