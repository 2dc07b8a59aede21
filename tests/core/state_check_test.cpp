/// @file state_check_test.cpp
/// Validation of particle states (sim/core/state_check.hpp). Tier: unit. Each bad state is
/// built by hand and must be rejected with a message naming the particle and the value; the
/// cell-list pair check is compared with a brute-force O(N^2) search on random configurations,
/// periodic and Lees-Edwards. Seeds are fixed.
#include "sim/core/state_check.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sim/core/error.hpp"

namespace granular::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Simple-cubic lattice of m^3 unit spheres with spacing a, centred in the primary cell.
ParticleState lattice(int m, double a, bool with_omega, bool with_le) {
  ParticleState s;
  s.time = 3.25;
  s.box.length = Vec3::Constant(m * a);
  s.box.shear_rate = with_le ? 1.0 : 0.0;
  s.box.le_offset = with_le ? 0.37 * m * a : 0.0;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      for (int k = 0; k < m; ++k) {
        s.x.emplace_back((i + 0.5) * a - 0.5 * m * a, (j + 0.5) * a - 0.5 * m * a,
                         (k + 0.5) * a - 0.5 * m * a);
      }
    }
  }
  const std::size_t n = s.x.size();
  s.v.assign(n, Vec3(0.1, -0.2, 0.3));
  s.image.assign(n, Int3::Zero());
  s.species.assign(n, 0);
  for (std::size_t i = 0; i < n; i += 2) s.species[i] = 1;
  if (with_omega) s.omega.assign(n, Vec3(1.0, 0.0, -1.0));
  if (with_le) s.le_shift_x.assign(n, 0.5);
  return s;
}

StateCheckOptions hard(std::size_t species = 2) {
  StateCheckOptions o;
  o.species_count = species;
  o.hard_spheres = true;
  return o;
}

/// Expects check_state to throw SimulationError whose message contains every one of `parts`.
void expect_rejected(const ParticleState& s, const StateCheckOptions& opt,
                     const std::vector<std::string>& parts) {
  try {
    check_state(s, opt);
    ADD_FAILURE() << "state accepted; expected: " << parts.front();
  } catch (const SimulationError& e) {
    for (const auto& p : parts) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what() << " / " << p;
    }
  }
}

TEST(StateCheck, ValidStatesPass) {
  EXPECT_NO_THROW(check_state(lattice(6, 1.0, true, true), hard()));  // touching spheres
  EXPECT_NO_THROW(check_state(lattice(5, 1.3, false, false), hard()));
  EXPECT_NO_THROW(check_state(lattice(2, 1.0, false, true), hard()));  // fewer than 3 cells
  ParticleState soft = lattice(4, 0.8, false, false);  // DEM overlaps by construction
  EXPECT_NO_THROW(check_state(soft, StateCheckOptions{.species_count = 2}));
  ParticleState empty;
  EXPECT_NO_THROW(check_state(empty, hard()));
}

TEST(StateCheck, NonFiniteValuesNameTheParticle) {
  const ParticleState base = lattice(4, 1.1, true, true);
  ParticleState s = base;
  s.x[7][1] = kNaN;
  expect_rejected(s, hard(), {"particle 7", "position", "nan", "not finite"});
  s = base;
  s.v[12][0] = kInf;
  expect_rejected(s, hard(), {"particle 12", "velocity", "inf"});
  s = base;
  s.omega[3][2] = -kInf;
  expect_rejected(s, hard(), {"particle 3", "spin", "-inf"});
  s = base;
  s.le_shift_x[9] = kNaN;
  expect_rejected(s, hard(), {"particle 9", "le_shift_x"});
  s = base;
  s.time = kNaN;
  expect_rejected(s, hard(), {"time", "nan"});
  s = base;
  s.box.length[2] = kNaN;
  expect_rejected(s, hard(), {"box edge Lz", "nan"});
  s = base;
  s.box.length[0] = 0.0;
  expect_rejected(s, hard(), {"box edge Lx", "<= 0"});
  s = base;
  s.box.le_offset = kInf;
  expect_rejected(s, hard(), {"Lees-Edwards offset", "inf"});
  s = base;
  s.box.le_offset = 1.5 * s.box.length[0];
  expect_rejected(s, hard(), {"Lees-Edwards offset", "outside"});
  s = base;
  s.box.shear_rate = kNaN;
  expect_rejected(s, hard(), {"shear rate"});
}

TEST(StateCheck, PositionsOutsideThePrimaryCell) {
  const ParticleState base = lattice(4, 1.1, false, false);
  const double half = 0.5 * base.box.length[0];
  ParticleState s = base;
  s.x[5][0] = half + 0.01;
  expect_rejected(s, hard(), {"particle 5", "outside the box along x"});
  s = base;
  s.x[6][2] = -half - 1.0;
  expect_rejected(s, hard(), {"particle 6", "outside the box along z"});
  s = base;
  s.x[6][1] = 3.0 * half;
  expect_rejected(s, StateCheckOptions{.species_count = 2}, {"particle 6", "along y"});
  // Rounding at the faces is tolerated.
  s = base;
  s.x[0] = Vec3(-half, -half * (1.0 + 1e-12), half * (1.0 + 1e-12));
  EXPECT_NO_THROW(check_state(s, StateCheckOptions{.species_count = 2}));
}

TEST(StateCheck, SpeciesOutOfRange) {
  ParticleState s = lattice(3, 1.2, false, false);
  s.species[4] = 2;
  expect_rejected(s, hard(2), {"particle 4", "species index 2", "2 species"});
  EXPECT_NO_THROW(check_state(s, hard(3)));
  s.species[4] = 255;
  expect_rejected(s, hard(3), {"particle 4", "species index 255"});
}

TEST(StateCheck, ArrayLengthsMustAgree) {
  const ParticleState base = lattice(3, 1.2, true, true);
  ParticleState s = base;
  s.v.pop_back();
  expect_rejected(s, hard(), {"v has 26 entries for 27 particles"});
  s = base;
  s.species.push_back(0);
  expect_rejected(s, hard(), {"species"});
  s = base;
  s.omega.resize(3);
  expect_rejected(s, hard(), {"omega"});
  s = base;
  s.le_shift_x.clear();  // optional: may be empty
  EXPECT_NO_THROW(check_state(s, hard()));
}

/// Two spheres in a box of edge 10 with the given Lees-Edwards offset.
ParticleState pair_state(double le_offset, const Vec3& a, const Vec3& b) {
  ParticleState s;
  s.box.length = Vec3(10.0, 10.0, 10.0);
  s.box.shear_rate = 1.0;
  s.box.le_offset = le_offset;
  s.x = {a, b};
  s.v.assign(2, Vec3::Zero());
  s.image.assign(2, Int3::Zero());
  s.species.assign(2, 0);
  return s;
}

/// Two spheres near the z faces (0.4 apart in z across the face) whose separation depends on
/// the Lees-Edwards offset.
ParticleState le_pair(double le_offset, double x_top, double x_bottom) {
  return pair_state(le_offset, Vec3(x_top, 0.0, 4.8), Vec3(x_bottom, 0.0, -4.8));
}

TEST(StateCheck, OverlapsInTheBulkAndAcrossPeriodicFaces) {
  const ParticleState base = lattice(5, 1.2, false, false);  // L = 6
  ParticleState s = base;
  s.x[31] = s.x[30] + Vec3(0.0, 0.0, 0.999);  // 30 and 31 are z neighbours (spacing 1.2)
  expect_rejected(s, hard(), {"particles 30 and 31 overlap", "0.999"});
  // Across the x and y faces (minimum image): 0.5 apart.
  expect_rejected(pair_state(0.0, Vec3(-4.8, 0.0, 0.0), Vec3(4.7, 0.0, 0.0)), hard(1),
                  {"particles 0 and 1 overlap", "0.5"});
  expect_rejected(pair_state(0.0, Vec3(1.0, 4.9, 2.0), Vec3(1.0, -4.6, 2.0)), hard(1),
                  {"particles 0 and 1 overlap"});
  EXPECT_NO_THROW(check_state(pair_state(0.0, Vec3(-4.8, 0.0, 0.0), Vec3(4.1, 0.0, 0.0)), hard(1)));
  // Within the tolerance: accepted.
  s = base;
  s.x[31] = s.x[30] + Vec3(0.0, 0.0, 1.0 - 1e-12);
  EXPECT_NO_THROW(check_state(s, hard()));
  s.x[31] = s.x[30] + Vec3(0.0, 0.0, 1.0 - 1e-6);
  expect_rejected(s, hard(), {"particles 30 and 31"});
}

TEST(StateCheck, LeesEdwardsImagesAreShifted) {
  // The image of the bottom sphere above the top face sits at x_bottom + le_offset.
  expect_rejected(le_pair(3.0, 1.0, -2.0), hard(1), {"particles 0 and 1 overlap"});
  // Same x: overlapping only if the shift were ignored.
  EXPECT_NO_THROW(check_state(le_pair(3.0, 1.0, 1.0), hard(1)));
  // Shift wrapping around x: image at 4.5 + 7 = 11.5 = 1.5 - 10.
  expect_rejected(le_pair(7.0, 1.5, 4.5), hard(1), {"particles 0 and 1 overlap"});
  EXPECT_NO_THROW(check_state(le_pair(0.0, 1.0, 3.0), hard(1)));
  expect_rejected(le_pair(0.0, 1.0, 1.2), hard(1), {"particles 0 and 1 overlap"});
}

/// Minimum LE image distance by brute force over all pairs and the 27 neighbouring images.
double brute_force_min_distance(const ParticleState& s) {
  const Vec3& L = s.box.length;
  double best = kInf;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      for (int a = -1; a <= 1; ++a) {
        for (int b = -1; b <= 1; ++b) {
          for (int c = -1; c <= 1; ++c) {
            // Image of j shifted by c boxes along z carries an x shift of c * le_offset.
            Vec3 img = s.x[j] + Vec3(a * L[0] + c * s.box.le_offset, b * L[1], c * L[2]);
            best = std::min(best, (s.x[i] - img).norm());
            img[0] -= L[0] * std::round((img[0] - s.x[i][0]) / L[0]);  // x wrap after the shift
            best = std::min(best, (s.x[i] - img).norm());
          }
        }
      }
    }
  }
  return best;
}

TEST(StateCheck, CellListAgreesWithBruteForce) {
  std::mt19937_64 rng(424242);
  int rejected = 0;
  int accepted = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::uniform_real_distribution<double> len(2.5, 7.0);
    ParticleState s;
    s.box.length = Vec3(len(rng), len(rng), len(rng));
    s.box.shear_rate = 1.0;
    s.box.le_offset = std::uniform_real_distribution<double>(0.0, s.box.length[0])(rng);
    const int n = std::uniform_int_distribution<int>(2, 12)(rng);
    for (int i = 0; i < n; ++i) {
      Vec3 x;
      for (int d = 0; d < 3; ++d) {
        x[d] = std::uniform_real_distribution<double>(-0.5, 0.5)(rng) * s.box.length[d];
      }
      s.x.push_back(x);
    }
    s.v.assign(s.size(), Vec3::Zero());
    s.image.assign(s.size(), Int3::Zero());
    s.species.assign(s.size(), 0);
    const double r = brute_force_min_distance(s);
    if (std::abs(r - 1.0) < 1e-6) continue;  // too close to call
    const bool overlap = r < 1.0;
    try {
      check_state(s, hard(1));
      ++accepted;
      EXPECT_FALSE(overlap) << "trial " << trial << ": missed an overlap at distance " << r;
    } catch (const SimulationError& e) {
      ++rejected;
      EXPECT_TRUE(overlap) << "trial " << trial << ": " << e.what() << " (true minimum " << r
                           << ")";
    }
  }
  EXPECT_GT(rejected, 20);  // both outcomes are exercised
  EXPECT_GT(accepted, 20);
}

TEST(StateCheck, LargeStateIsLinearInTime) {
  const ParticleState s = lattice(40, 1.02, true, true);  // 64000 spheres
  const auto t0 = std::chrono::steady_clock::now();
  check_state(s, hard());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("seconds", std::to_string(seconds));
  EXPECT_LT(seconds, 5.0);  // ~0.05 s measured; an O(N^2) search takes minutes
}

TEST(StateCheck, InvalidOptionsAreRejected) {
  const ParticleState s = lattice(2, 1.1, false, false);
  EXPECT_THROW(check_state(s, StateCheckOptions{.species_count = 0}), std::invalid_argument);
  EXPECT_THROW(check_state(s, StateCheckOptions{.species_count = 2, .diameter = -1.0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace granular::core
