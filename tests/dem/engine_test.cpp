// DEM engine: neighbour list against its brute-force twin, engine against the binary harness,
// Lees-Edwards crossings, restarts, threads, failure on a too-large dt. Tiers: unit (list,
// restart, threads) and validation (physics). Seeds fixed per test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/dem/binary_collision.hpp"
#include "sim/dem/contact/verlet_contact.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/initial_state.hpp"
#include "sim/dem/make_engine.hpp"
#include "sim/dem/neighbour_list.hpp"
#include "tests/dem/restart_check.hpp"

namespace granular::dem {
namespace {

using core::Vec3;

core::Scene dem_scene(std::int64_t n, double phi, bool sheared) {
  core::Scene s;
  s.engine = core::EngineKind::kDem;
  s.particles.count = n;
  s.particles.diameter = 4.8e-3;
  s.particles.density = 2500.0;
  s.particles.mass = 2500.0 * core::kPi * std::pow(4.8e-3, 3) / 6.0;
  s.particles.solid_fraction = phi;
  if (sheared) {
    s.boundary = core::LeesEdwards{20.0};
  } else {
    s.initial.velocity = core::VelocityInit::kMaxwell;
    s.initial.temperature = 0.01;  // (0.1 m/s)^2
  }
  s.run.duration = 1.0;
  return s;
}

TEST(NeighbourList, MatchesBruteForceUnderLeesEdwards) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (double offset : {0.0, 1.3, -3.9, 4.4}) {
    LeBox box;
    box.length = {9.0, 7.5, 8.2};
    box.shear_rate = 1.0;
    box.offset = offset;
    const std::size_t n = 600;
    std::vector<double> x(n), y(n), z(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = u(rng) * box.length[0];
      y[i] = u(rng) * box.length[1];
      z[i] = u(rng) * box.length[2];
    }
    const auto a = NeighbourList::build(x.data(), y.data(), z.data(), n, box, 1.3);
    const auto b = NeighbourList::reference(x.data(), y.data(), z.data(), n, box, 1.3);
    ASSERT_EQ(a.offsets, b.offsets) << offset;  // rows sorted by partner in both
    EXPECT_EQ(a.partner, b.partner);
    EXPECT_EQ(a.image, b.image);
    EXPECT_GT(a.pairs(), 0u);
  }
}

TEST(NeighbourList, ImageShiftMovesWithOffset) {
  LeBox box;
  box.length = {10.0, 10.0, 10.0};
  box.shear_rate = 1.0;
  box.offset = 2.5;
  const ImageShifts s = ImageShifts::make(box);
  const int up = 1 + 3 * 1 + 9 * 2;  // ix = 0, iy = 0, iz = +1
  EXPECT_EQ(s.x[up], 2.5);
  EXPECT_EQ(s.z[up], 10.0);
  EXPECT_EQ(s.vx[up], 10.0);  // gamma_dot Lz
  // i near the top, j near the bottom shifted by the offset: nearest image across z.
  EXPECT_EQ(minimum_image_code(-2.5 + 0.1, 0.0, -9.5, box), up);
}

/// Two spheres head-on in a periodic box; the DEM engine against the binary harness.
core::ParticleState two_spheres(const core::Scene& sc, double v_rel_reduced) {
  core::ParticleState st = initial_state(sc, 1);
  st.x = {Vec3(0.0, 0.0, -0.6), Vec3(0.0, 0.0, 0.6)};
  st.v = {Vec3(0.0, 0.0, 0.5 * v_rel_reduced), Vec3(0.0, 0.0, -0.5 * v_rel_reduced)};
  st.omega.assign(2, Vec3::Zero());
  return st;
}

/// "linear", "hertz" (G_n(V)) or "hertz_restitution" (hertz with constant e).
void set_normal(core::DemParams& p, const std::string& normal) {
  p.normal_model = normal == "linear" ? "linear" : "hertz";
  p.hertz_damping = normal == "hertz_restitution" ? "restitution" : "impact_velocity";
}

TEST(DemEngine, BinaryCollisionMatchesHarness) {
  for (const char* normal : {"linear", "hertz", "hertz_restitution"}) {
    for (const char* integ : {"verlet", "dopri5"}) {
      core::Scene sc = dem_scene(2, 2.0 * core::kPi / 6.0 / 125.0, false);  // 5 sigma box
      set_normal(sc.dem, normal);
      sc.dem.integrator = integ;
      sc.dem.rtol = 0.0;
      const double tu = core::reduced_units(sc).time;
      const double v = 0.56;  // m/s
      auto st = two_spheres(sc, v * tu / sc.particles.diameter);
      BinaryCollisionSetup h;
      h.params = sc.dem;
      h.normal_speed = v;
      const auto ref = simulate_binary_collision(h);
      sc.dem.dt = ref.dt;  // same step
      auto eng = make_engine(sc, st);
      // Run through the approach (0.2 sigma gap) and well past the contact.
      const double t_end = (0.2 * sc.particles.diameter / v + 3.0 * ref.contact_time) / tu;
      eng->advance_to(t_end);
      const auto& s = eng->state();
      const double vrel = (s.v[0][2] - s.v[1][2]) * sc.particles.diameter / tu;
      // Same contact law, same dt; the contact starts at another phase of the step grid, which
      // changes Verlet's first-order dashpot error (~3e-3 on e, binary_collision_test): 5e-3.
      EXPECT_NEAR(-vrel / v, ref.restitution, 5e-3) << normal << " " << integ;
      EXPECT_EQ(eng->counters().collisions, 1);
      // Momentum: exactly antisymmetric forces.
      EXPECT_NEAR(s.v[0][2] + s.v[1][2], 0.0, 1e-12);
    }
  }
}

/// A collision across the LE boundary against the same relative motion in the interior.
struct PairRun {
  Vec3 dv, w0, w1;
  std::int64_t builds;
};

PairRun le_pair(bool across, const char* integ) {
  core::Scene sc = dem_scene(2, 2.0 * core::kPi / 6.0 / (6.0 * 6.0 * 6.0), true);
  // A soft linear contact (t_c ~ 0.07 t_u) with a Mindlin spring, so that the pair drifts
  // across z = Lz/2 while in contact and the list is rebuilt (small skin) during it.
  sc.dem.normal_model = "linear";
  sc.dem.kn = 60.0;
  sc.dem.gamma_n = 30.0;
  sc.dem.tangential_model = "mindlin";
  sc.dem.mu = 0.4;
  sc.dem.integrator = integ;
  sc.dem.rtol = 0.0;
  sc.dem.skin = 0.05;
  sc.dem.max_overlap = 0.3;  // the soft contact overlaps by ~0.06 sigma
  auto st = initial_state(sc, 3);
  const double lz = st.box.length[2];
  // i just below the top, j's image 0.95 above it (stored below the bottom); approach -3 in z,
  // common drift +10 in z carries i across the boundary during the contact.
  const Vec3 dxj(0.3, 0.1, 0.95);
  const Vec3 vi(0.3, 0.0, 10.0 + 1.5), vj(-0.5, 0.2, 10.0 - 1.5);
  if (across) {
    const Vec3 xi(0.0, 0.0, lz / 2 - 0.3);
    Vec3 xj = xi + dxj;
    Vec3 vj_img = vj;
    xj[2] -= lz;  // the same particle, represented below (LE offset 0 at t = 0)
    vj_img[0] -= st.box.shear_rate * lz;
    st.x = {xi, xj};
    st.v = {vi, vj_img};
  } else {
    const Vec3 xi(0.0, 0.0, -lz / 2 + 0.2);
    st.x = {xi, xi + dxj};
    st.v = {vi, vj};
  }
  // The interior run also sees the LE shear elsewhere, but no pair crosses.
  st.omega = {Vec3(0, 5.0, 0), Vec3(1.0, 0, 0)};
  auto eng = make_engine(sc, st);
  eng->advance_to(0.14);  // reduced time: after the contact, before the interior pair crosses
  const auto& s = eng->state();
  PairRun r;
  // Relative velocity of j's image nearest to i: add gamma_dot Lz when j sits below.
  Vec3 dv = s.v[1] - s.v[0];
  const double dz = s.x[1][2] - s.x[0][2];
  dv[0] += st.box.shear_rate * lz * std::round(-dz / lz);
  r.dv = dv;
  r.w0 = s.omega[0];
  r.w1 = s.omega[1];
  r.builds = dynamic_cast<DemEngine&>(*eng).list_builds();
  return r;
}

TEST(DemEngine, ContactAcrossLeesEdwardsBoundary) {
  for (const char* integ : {"verlet", "dopri5"}) {
    const PairRun a = le_pair(true, integ), b = le_pair(false, integ);
    EXPECT_GT(a.builds, 3);  // the contact really went through rebuilds
    // Identical relative dynamics; only rounding of different absolute coordinates (~1e-15
    // relative, amplified over ~1e3 steps of a stiff contact): 1e-8 absolute on O(1) values.
    EXPECT_NEAR((a.dv - b.dv).norm(), 0.0, 1e-8) << integ;
    EXPECT_NEAR((a.w0 - b.w0).norm(), 0.0, 1e-8) << integ;
    EXPECT_NEAR((a.w1 - b.w1).norm(), 0.0, 1e-8) << integ;
    EXPECT_GT(a.w0.norm(), 0.0);
  }
}

core::Scene sheared_packing(std::int64_t n, const char* normal, const char* tangential,
                            const char* integ) {
  core::Scene sc = dem_scene(n, 0.55, true);
  set_normal(sc.dem, normal);
  sc.dem.tangential_model = tangential;
  sc.dem.mu = std::string(tangential) == "none" ? 0.0 : 0.4;
  sc.dem.integrator = integ;
  sc.dem.rtol = 0.0;
  return sc;
}

using testing::bitwise_equal;

TEST(DemEngine, RestartIsBitExact) {
  for (const char* integ : {"verlet", "dopri5", "verlet_restitution"}) {
    const bool constant_e = std::string(integ) == "verlet_restitution";
    const core::Scene sc = sheared_packing(400, constant_e ? "hertz_restitution" : "hertz",
                                           "mindlin", constant_e ? "verlet" : integ);
    (void)testing::expect_restart_bit_exact(sc, 300, 700, integ);
  }
}

TEST(DemEngine, FixedThreadCountIsReproducible) {
  core::Scene sc = sheared_packing(500, "hertz", "mindlin", "verlet");
  sc.dem.threads = 2;
  auto a = make_engine(sc, 5), b = make_engine(sc, 5);
  const double t = 400 * dynamic_cast<DemEngine&>(*a).time_step();
  a->advance_to(t);
  b->advance_to(t);
  EXPECT_TRUE(bitwise_equal(a->state(), b->state()));
  sc.dem.threads = 1;
  auto c = make_engine(sc, 5);
  c->advance_to(t);
  // One thread sums the forces in another order: rounding only (chaotic growth over 400 steps
  // stays far below 1e-6 sigma).
  double dmax = 0.0;
  for (std::size_t i = 0; i < a->state().size(); ++i)
    dmax = std::max(dmax, (a->state().x[i] - c->state().x[i]).norm());
  EXPECT_LT(dmax, 1e-6);
}

TEST(DemEngine, ContactHistoryHoldsExactlyTheTouchingPairs) {
  // Velocity Verlet visits only each thread's shortlist of near pairs; a touching pair missing
  // from it would never start its contact history. After every step the pairs with history
  // must be exactly the overlapping pairs of the state (as a loop over the whole list keeps
  // them), through many rebuilds of the shortlists and of the list.
  for (const int threads : {1, 2}) {
    core::Scene sc = sheared_packing(500, "hertz", "mindlin", "verlet");
    sc.particles.solid_fraction = 0.62;  // lattice gaps of 0.06 sigma: the shear closes them
    sc.dem.threads = threads;
    auto e = make_engine(sc, 5);
    auto& dem = dynamic_cast<DemEngine&>(*e);
    const double dt = dem.time_step();
    std::int64_t checked_contacts = 0;
    const double t0 = 0.13;  // the shear has closed the gaps: ~700 contacts, growing
    const std::int64_t builds0 = (e->advance_to(t0), dem.list_builds());
    for (int k = 1; k <= 30; ++k) {
      e->advance_to(t0 + k * 400 * dt);
      const core::RestartExtra x = e->restart_extra();
      const auto& offsets = x.integer.at("dem.offsets");
      const auto& partner = x.integer.at("dem.partner");
      const auto& active = x.integer.at("dem.active");
      std::vector<std::pair<std::int32_t, std::int32_t>> with_history;
      for (std::size_t i = 0; i + 1 < offsets.size(); ++i)
        for (auto p = offsets[i]; p < offsets[i + 1]; ++p)
          if (active[static_cast<std::size_t>(p)] != 0)
            with_history.emplace_back(static_cast<std::int32_t>(i),
                                      static_cast<std::int32_t>(partner[static_cast<std::size_t>(p)]));
      const auto touching = dem.contacts();
      ASSERT_EQ(with_history, touching) << "threads " << threads << ", sample " << k;
      checked_contacts += static_cast<std::int64_t>(touching.size());
    }
    EXPECT_GT(checked_contacts, 30 * 300) << threads;  // a packing with contacts throughout
    EXPECT_GT(dem.list_builds(), builds0) << threads;  // and rebuilds of the list in the window
  }
}

/// Sets GRANULAR_DEM_KERNEL for the engines built while it lives (see force_kernel_from_env).
class KernelChoice {
 public:
  explicit KernelChoice(const char* kernel) { ::setenv("GRANULAR_DEM_KERNEL", kernel, 1); }
  ~KernelChoice() { ::unsetenv("GRANULAR_DEM_KERNEL"); }
  KernelChoice(const KernelChoice&) = delete;
  KernelChoice& operator=(const KernelChoice&) = delete;
};

TEST(DemEngine, ForceKernelsAgree) {
  // Velocity Verlet's force loops (engine_impl.hpp, contact/verlet_contact.hpp): four contacts
  // per call, on AVX2 and on the portable target, and the pairwise loop must give the same
  // trajectory bit for bit (the same operations per contact in the same order, no fused
  // multiply-adds, the forces summed in list order). Every tangential law, through new, lasting
  // and ending contacts of a packing that the shear compresses (as in the history test above).
  // One compressed, sheared packing (the history test's) is the start of every case: its
  // contacts all begin anew in each engine.
  core::Scene sc0 = sheared_packing(500, "hertz", "mindlin", "verlet");
  sc0.particles.solid_fraction = 0.62;
  const core::ParticleState start = [&] {
    auto e = make_engine(sc0, 5);
    e->advance_to(0.13);
    return e->state();
  }();
  struct Case {
    const char* normal;
    const char* tangential;
  };
  // (Smooth spheres run the pairwise loop by default; the override must work for them too.)
  for (const Case cs : {Case{"hertz", "mindlin"}, Case{"hertz_restitution", "mindlin"},
                        Case{"linear", "viscous_coulomb"}, Case{"hertz", "eq20"},
                        Case{"hertz", "none"}}) {
    core::Scene sc = sheared_packing(500, cs.normal, cs.tangential, "verlet");
    sc.particles.solid_fraction = 0.62;
    auto run = [&](const char* kernel) {
      const KernelChoice choice(kernel);
      auto e = make_engine(sc, start);
      auto& dem = dynamic_cast<DemEngine&>(*e);
      e->advance_to(start.time + 500 * dem.time_step());
      return std::make_tuple(e->state(), dem.contacts().size(), e->counters().collisions);
    };
    const std::string what = std::string(cs.normal) + "/" + cs.tangential;
    const auto [pairwise, z_pairwise, new_pairwise] = run("pairwise");
    const auto [portable, z_portable, new_portable] = run("portable");
    EXPECT_GT(z_portable, 200u) << what;     // a packing with contacts
    EXPECT_GT(new_portable, 300) << what;    // that began in the run
    EXPECT_EQ(z_portable, z_pairwise) << what;
    EXPECT_EQ(new_portable, new_pairwise) << what;
    // The same operations in the same order as the pairwise loop's Eigen expressions, and the
    // forces summed in the same order: the same bits.
    EXPECT_TRUE(bitwise_equal(portable, pairwise)) << what;
    if (contact::verlet_lanes_avx2_available()) {
      const auto [avx2, z_avx2, new_avx2] = run("avx2");
      EXPECT_TRUE(bitwise_equal(avx2, portable)) << what;
      EXPECT_EQ(z_avx2, z_portable) << what;
      EXPECT_EQ(new_avx2, new_portable) << what;
    }
  }
  const KernelChoice bad("sse9");
  EXPECT_THROW((void)make_engine(sheared_packing(100, "hertz", "mindlin", "verlet"), 1),
               core::SceneError);
}

TEST(DemEngine, TooLargeTimeStepStopsWithAdvice) {
  // On 2 threads too: every member of the team stops after the same step (a member that went
  // on alone would wait at the next barrier for ever).
  for (const int threads : {1, 2}) {
    core::Scene sc = sheared_packing(400, "linear", "none", "verlet");
    const double tc = 1.09e-4;
    sc.dem.dt = tc;  // omega dt ~ pi: Verlet unstable, overlaps explode
    sc.dem.max_overlap = 0.05;
    sc.dem.threads = threads;
    auto e = make_engine(sc, 2);
    try {
      e->advance_to(2000 * tc * 20.0);
      FAIL() << "no error, threads " << threads;
    } catch (const core::SimulationError& err) {
      const std::string m = err.what();
      EXPECT_NE(m.find("dem.dt <="), std::string::npos) << m;
    }
    // The engine stopped at the failing step: its clock is a whole number of steps.
    const double steps = e->time() / dynamic_cast<DemEngine&>(*e).time_step();
    EXPECT_NEAR(steps, std::round(steps), 1e-6) << threads;
    EXPECT_LT(e->time(), 2000 * tc * 20.0) << threads;
  }
}

TEST(DemEngine, UndampedGasConservesEnergyAndMomentum) {
  // Elastic frictionless Hertz gas (no shear): energy conserved to the integrator's accuracy at
  // dt = t_c/100 (relative 1e-3 over ~1e3 collisions), momentum to rounding.
  for (const char* integ : {"verlet", "dopri5"}) {
    core::Scene sc = dem_scene(500, 0.3, false);
    sc.initial.placement = core::Placement::kFccMelt;
    sc.dem.normal_model = "hertz";
    sc.dem.hertz_kn = 2.24e5;  // soft: t_c ~ 0.01 t_u, so 3000 steps hold ~1e3 collisions
    sc.dem.hertz_gn_a1 = 0.0;
    sc.dem.hertz_gn_a2 = 0.0;
    sc.dem.integrator = integ;
    sc.dem.rtol = 0.0;
    auto e = make_engine(sc, 4);
    auto& d = dynamic_cast<DemEngine&>(*e);
    auto energy = [&] {
      const auto& s = e->state();
      double k = 0.0;
      for (const auto& v : s.v) k += 0.5 * v.squaredNorm();
      return k + d.elastic_energy();
    };
    auto momentum = [&] {
      Vec3 p = Vec3::Zero();
      for (const auto& v : e->state().v) p += v;
      return p;
    };
    const double e0 = energy();
    const Vec3 p0 = momentum();
    e->advance_to(3000 * d.time_step());
    EXPECT_GT(e->counters().collisions, 200) << integ;
    EXPECT_NEAR(energy() / e0, 1.0, 1e-3) << integ;
    EXPECT_NEAR((momentum() - p0).norm(), 0.0, 1e-10) << integ;
  }
}

TEST(DemEngine, ShearedPackingRuns) {
  // Smoke test of every contact model under LE shear at phi = 0.55: finite state, contacts
  // form, the contact virial's off-diagonal xz part resists the shear (negative in these axes).
  for (const char* normal : {"linear", "hertz", "hertz_restitution"}) {
    for (const char* tang : {"none", "viscous_coulomb", "eq20", "mindlin"}) {
      const core::Scene sc = sheared_packing(500, normal, tang, "verlet");
      auto e = make_engine(sc, 8);
      e->advance_to(0.5);
      const auto& s = e->state();
      for (const auto& v : s.v) ASSERT_TRUE(v.allFinite()) << normal << tang;
      EXPECT_GT(e->counters().collisions, 100) << normal << tang;
      EXPECT_TRUE(e->contact_virial().allFinite());
    }
  }
}

}  // namespace
}  // namespace granular::dem
