// Cost per call of the EDMD collision-time kernels (sim/edmd/prediction.hpp).
// Pairs are drawn like neighbour-list candidates in a dense gas (reduced units sigma = 1,
// unit thermal speed): |r| uniform in [1, 2], velocities Gaussian, so about half the pairs
// recede or miss (early exits) and the rest collide. The quartic cases add the relative
// acceleration of a free particle against a wall particle under gravity, a = (0, 0, -g).
// Fixed seed; each benchmark cycles through the same 4096 pairs.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "sim/core/vec.hpp"
#include "sim/edmd/prediction.hpp"

namespace {

using granular::core::Vec3;

struct Pair {
  Vec3 r, v;
};

std::vector<Pair> make_pairs(bool hits_only, const Vec3& a) {
  std::mt19937_64 rng(2002);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u12(1.0, 2.0);
  std::vector<Pair> pairs;
  while (pairs.size() < 4096) {
    const Vec3 dir = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
    const Pair p{u12(rng) * dir, Vec3(n01(rng), n01(rng), n01(rng))};
    if (hits_only && !(granular::edmd::quartic_contact_time(p.r, p.v, a, 1.0) < 1e300)) continue;
    pairs.push_back(p);
  }
  return pairs;
}

// The textbook discriminant b^2 - v^2 c, for comparison with the kernel's Lagrange form.
double quadratic_naive(const Vec3& r, const Vec3& v, double sigma) {
  const double b = r.dot(v);
  if (b >= 0.0) return granular::core::kNever;
  const double c = r.squaredNorm() - sigma * sigma;
  if (c <= 0.0) return 0.0;
  const double disc = b * b - v.squaredNorm() * c;
  if (disc < 0.0) return granular::core::kNever;
  return c / (std::sqrt(disc) - b);
}

template <class F>
void run(benchmark::State& state, const std::vector<Pair>& pairs, F f) {
  std::size_t i = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i];
    benchmark::DoNotOptimize(f(p.r, p.v));
    i = (i + 1) & 4095u;
  }
  state.SetItemsProcessed(state.iterations());
}

const Vec3 kGravity(0.0, 0.0, -1.0);

void BM_Quadratic(benchmark::State& state) {
  static const auto pairs = make_pairs(false, Vec3::Zero());
  run(state, pairs, [](const Vec3& r, const Vec3& v) {
    return granular::edmd::quadratic_contact_time(r, v, 1.0);
  });
}
void BM_QuadraticNaiveDiscriminant(benchmark::State& state) {
  static const auto pairs = make_pairs(false, Vec3::Zero());
  run(state, pairs, [](const Vec3& r, const Vec3& v) { return quadratic_naive(r, v, 1.0); });
}
void BM_QuadraticHitsOnly(benchmark::State& state) {
  static const auto pairs = make_pairs(true, Vec3::Zero());
  run(state, pairs, [](const Vec3& r, const Vec3& v) {
    return granular::edmd::quadratic_contact_time(r, v, 1.0);
  });
}
void BM_Quartic(benchmark::State& state) {
  static const auto pairs = make_pairs(false, kGravity);
  run(state, pairs, [](const Vec3& r, const Vec3& v) {
    return granular::edmd::quartic_contact_time(r, v, kGravity, 1.0);
  });
}
void BM_QuarticHitsOnly(benchmark::State& state) {
  static const auto pairs = make_pairs(true, kGravity);
  run(state, pairs, [](const Vec3& r, const Vec3& v) {
    return granular::edmd::quartic_contact_time(r, v, kGravity, 1.0);
  });
}
void BM_QuarticTinyAcceleration(benchmark::State& state) {
  static const Vec3 a(0.0, 0.0, -1e-9);
  static const auto pairs = make_pairs(false, a);
  run(state, pairs, [](const Vec3& r, const Vec3& v) {
    return granular::edmd::quartic_contact_time(r, v, a, 1.0);
  });
}

BENCHMARK(BM_Quadratic);
BENCHMARK(BM_QuadraticNaiveDiscriminant);
BENCHMARK(BM_QuadraticHitsOnly);
BENCHMARK(BM_Quartic);
BENCHMARK(BM_QuarticHitsOnly);
BENCHMARK(BM_QuarticTinyAcceleration);

}  // namespace
