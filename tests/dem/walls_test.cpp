// DEM engine between rough walls (sim/dem/wall_list.hpp, the wall terms of engine_impl.hpp): the
// wall list against its brute-force twin, the static balance of a bed under gravity, energy
// bookkeeping with elastic contacts, contact history across the periodic faces, restarts and
// threads, and the overlap error that names a wall particle. Seeds fixed per test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/core/walls.hpp"
#include "sim/dem/contact/verlet_contact.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/make_engine.hpp"
#include "sim/dem/wall_list.hpp"
#include "tests/dem/restart_check.hpp"

namespace granular::dem {
namespace {

using core::Vec3;

constexpr double kSigma = 4.8e-3;

/// Glass beads between walls of grain-sized wall particles; soft Hertz contacts (t_c ~ 1e-3
/// time units at these speeds) so that a test takes a few thousand steps.
core::Scene walls_scene(std::int64_t n, double phi, double gap_sigma, double v_top) {
  core::Scene s;
  s.engine = core::EngineKind::kDem;
  s.particles.count = n;
  s.particles.diameter = kSigma;
  s.particles.density = 2500.0;
  s.particles.mass = 2500.0 * core::kPi * std::pow(kSigma, 3) / 6.0;
  s.particles.solid_fraction = phi;
  core::Walls w;
  w.gap = gap_sigma * kSigma;
  w.diameter = kSigma;
  w.spacing = kSigma;
  w.jitter_xy = 0.1 * kSigma;
  w.jitter_z = 0.1 * kSigma;
  w.bottom_velocity = -v_top;
  w.top_velocity = v_top;
  s.boundary = w;
  s.initial.placement = phi > 0.25 ? core::Placement::kRandomDense : core::Placement::kRandom;
  if (v_top > 0.0) {
    s.initial.velocity = core::VelocityInit::kPaperShear;
  } else {
    s.initial.velocity = core::VelocityInit::kMaxwell;
    s.initial.temperature = 0.01;  // (0.1 m/s)^2
  }
  s.dem.normal_model = "hertz";
  s.dem.hertz_damping = "restitution";
  s.dem.restitution = 0.5;
  s.dem.hertz_kn = 2.24e6;
  s.dem.integrator = "verlet";
  s.dem.rtol = 0.0;
  s.run.duration = 1.0;
  return s;
}

/// 150 elastic (undamped Hertz), smooth beads between walls at rest under gravity, for the
/// energy bookkeeping tests.
core::Scene elastic_gas_under_gravity() {
  core::Scene sc = walls_scene(150, 0.15, 10.0, 0.0);
  sc.dem.hertz_damping = "impact_velocity";
  sc.dem.hertz_gn_a1 = 0.0;
  sc.dem.hertz_gn_a2 = 0.0;
  sc.body_force = core::UniformGravity{Vec3(0.0, 0.0, -9.81)};
  return sc;
}

/// The grains' kinetic and gravitational energy (reduced g along -z) and the contacts' elastic
/// energy.
double grain_energy(core::Engine& e, double g) {
  double k = 0.0;
  for (std::size_t i = 0; i < e.state().size(); ++i)
    k += 0.5 * e.state().v[i].squaredNorm() + g * e.state().x[i][2];
  return k + dynamic_cast<DemEngine&>(e).elastic_energy();
}

TEST(WallList, MatchesBruteForceAsTheWallsMove) {
  std::mt19937_64 rng(3);
  const double lx = 9.3, ly = 7.1, lz = 8.0;
  core::WallSpec spec;
  spec.spacing = 1.0;
  spec.jitter_xy = 0.1;
  spec.jitter_z = 0.2;
  const std::vector<core::Wall> walls = {core::make_wall(spec, lx, ly, lz, -1, -2.0),
                                         core::make_wall(spec, lx, ly, lz, +1, 3.7)};
  std::uniform_real_distribution<double> ux(-0.5 * lx, 0.5 * lx), uy(-0.5 * ly, 0.5 * ly),
      uz(-0.5 * lz + 0.3, 0.5 * lz - 0.3);
  const std::size_t n = 800;
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = ux(rng);
    y[i] = uy(rng);
    z[i] = uz(rng);
  }
  const WallGeometry g = WallGeometry::make(walls, lx, ly, {0.4, -1.1});
  // Times at which the walls have moved by fractions and multiples of the face.
  for (double t : {0.0, 0.37, 2.9, 11.3}) {
    const WallList a = WallList::build(x.data(), y.data(), z.data(), n, g, {g.wall[0].pose_at(t), g.wall[1].pose_at(t)}, 0.3);
    const WallList b = WallList::reference(x.data(), y.data(), z.data(), n, g, {g.wall[0].pose_at(t), g.wall[1].pose_at(t)}, 0.3);
    ASSERT_EQ(a.offsets, b.offsets) << t;
    EXPECT_EQ(a.code, b.code) << t;
    EXPECT_EQ(a.image, b.image) << t;
    std::size_t planes = 0;
    for (const auto c : a.code) planes += code_site(c) < 0;
    EXPECT_GT(a.entries(), 100u) << t;
    EXPECT_GT(planes, 0u) << t;
  }
}

TEST(WallList, AnEntryKeepsItsCodeWhenItsWallParticleCrossesTheFace) {
  // One wall particle just inside the +x face under a grain; the wall moves by 0.1 sigma along
  // +x, so the particle wraps to the -x face: the grain's entry keeps its code (the contact
  // history's key) and only its image changes, to one face length along +x.
  WallGeometry g;
  g.lx = 6.0;
  g.ly = 6.0;
  g.site_reach = 1.0;
  g.wall[0].side = -1;
  g.wall[0].plane_z = -3.0;
  g.wall[0].velocity_x = 1.0;
  g.wall[0].x = {2.95};
  g.wall[0].y = {0.0};
  g.wall[0].z = {-3.0};
  g.wall[1].side = 1;
  g.wall[1].plane_z = 3.0;
  const double x = 2.95, y = 0.0, z = -2.1;
  const WallList before = WallList::build(&x, &y, &z, 1, g, {WallPose{0.0, 0.0}, WallPose{}}, 0.3);
  const WallList after = WallList::build(&x, &y, &z, 1, g, {WallPose{0.1, 0.0}, WallPose{}}, 0.3);
  ASSERT_EQ(before.entries(), 1u);
  ASSERT_EQ(after.entries(), 1u);
  EXPECT_EQ(before.code[0], wall_code(0, 0));
  EXPECT_EQ(after.code[0], before.code[0]);
  EXPECT_EQ(image_ix(before.image[0]), 0);
  EXPECT_EQ(image_ix(after.image[0]), 1);
  EXPECT_NEAR(g.wrapped_x(0, 0, 0.1), -2.95, 1e-12);
}

/// Sums the contact force on each wall over the steps after `from` (reduced units).
class WallForceMeter final : public core::Observer {
 public:
  explicit WallForceMeter(double from) : from_(from) {}
  void on_wall_impulse(const core::WallImpulse& w) override {
    if (w.t <= from_) return;
    impulse_[static_cast<std::size_t>(w.wall)] += w.impulse;
    last_ = w.t;
  }
  [[nodiscard]] Vec3 mean_force(int wall) const {
    return impulse_[static_cast<std::size_t>(wall)] / (last_ - from_);
  }

 private:
  double from_, last_ = 0.0;
  std::array<Vec3, 2> impulse_{Vec3::Zero(), Vec3::Zero()};
};

TEST(DemWalls, RestingBedCarriesItsWeightOnTheBottomWall) {
  // Walls at rest, gravity along -z, e = 0.5: the bed settles, and over the last part of the
  // run the bottom wall carries the weight of every grain (N m g), the top wall (8 sigma of
  // empty gap above the bed) nothing, and no force acts along x or y. The residual motion of
  // the settled bed makes the mean differ from the weight by well below 1 % (measured 1.1e-3).
  core::Scene sc = walls_scene(200, 0.25, 14.0, 0.0);
  sc.body_force = core::UniformGravity{Vec3(0.0, 0.0, -9.81)};
  auto e = make_engine(sc, 2);
  auto& d = dynamic_cast<DemEngine&>(*e);
  const core::UnitSystem u = core::reduced_units(sc);
  const double g = 9.81 * u.time * u.time / u.length;
  const double t_settle = 6.0 * std::sqrt(2.0 * 10.0 / g);  // six free falls across the gap
  WallForceMeter meter(t_settle);
  e->add_observer(&meter);
  e->advance_to(1.5 * t_settle);
  const Vec3 bottom = meter.mean_force(0), top = meter.mean_force(1);
  const double weight = 200.0 * g;
  EXPECT_NEAR(-bottom[2] / weight, 1.0, 1e-2);
  EXPECT_NEAR(bottom[0] / weight, 0.0, 1e-3);
  EXPECT_NEAR(bottom[1] / weight, 0.0, 1e-3);
  EXPECT_EQ(top.norm(), 0.0);
  EXPECT_GT(d.wall_contact_count(), 20);
  for (const auto& x : e->state().x) EXPECT_LT(x[2], 0.5 * e->state().box.length[2] - 8.0);
}

TEST(DemWalls, ElasticBedUnderGravityConservesEnergy) {
  // e = 1 (undamped Hertz), smooth spheres, walls at rest: kinetic + gravitational + elastic
  // energy (grain pairs and wall contacts) is conserved to the Verlet error at dt = t_c/100,
  // measured 7e-6 of the initial kinetic energy over 40000 steps and hundreds of wall contacts.
  core::Scene sc = elastic_gas_under_gravity();
  auto e = make_engine(sc, 6);
  auto& d = dynamic_cast<DemEngine&>(*e);
  const core::UnitSystem u = core::reduced_units(sc);
  const double g = 9.81 * u.time * u.time / u.length;
  auto energy = [&] { return grain_energy(*e, g); };
  double kinetic0 = 0.0;
  for (const auto& v : e->state().v) kinetic0 += 0.5 * v.squaredNorm();
  const double e0 = energy();
  e->advance_to(40000 * d.time_step());
  EXPECT_GT(e->counters().wall_collisions, 100);
  EXPECT_NEAR((energy() - e0) / kinetic0, 0.0, 1e-4);
}

TEST(DemWalls, ContactHistorySurvivesTheWallsCrossingThePeriodicFaces) {
  // A frictional (Mindlin) bed sheared by walls at -+V, run twice: once as built, and once with
  // every grain and both walls shifted by half a face along x. The physics is the same, but the
  // wall particles cross the periodic faces at other times, and the lists are built around other
  // wrapped positions. The runs agree to rounding, amplified by the dense flow (measured 7e-8
  // sigma after 3000 steps; the two diverge to O(1) by 20000 steps, so this bound is for the
  // short run only). That the history is kept by an image-free code is checked by WallList.
  core::Scene sc = walls_scene(300, 0.4, 8.0, 0.2);
  sc.dem.tangential_model = "mindlin";
  sc.dem.mu = 0.5;
  sc.body_force = core::UniformGravity{Vec3(0.0, 0.0, -9.81)};
  auto a = make_engine(sc, 8);
  core::ParticleState shifted = a->state();
  const double lx = shifted.box.length[0];
  for (auto& x : shifted.x) x[0] += 0.5 * lx - (x[0] + 0.5 * lx >= 0.5 * lx ? lx : 0.0);
  shifted.box.wall_shift_x = {0.5 * lx, 0.5 * lx};
  auto b = make_engine(sc, shifted);
  const double t = 3000 * dynamic_cast<DemEngine&>(*a).time_step();
  a->advance_to(t);
  b->advance_to(t);
  EXPECT_GT(a->counters().wall_collisions, 50);
  double dmax = 0.0;
  for (std::size_t i = 0; i < a->state().size(); ++i) {
    double dx = b->state().x[i][0] - a->state().x[i][0] - 0.5 * lx;
    dx -= lx * std::round(dx / lx);
    dmax = std::max({dmax, std::abs(dx), (b->state().x[i] - a->state().x[i]).tail<2>().norm()});
  }
  EXPECT_LT(dmax, 1e-6);
}

using testing::bitwise_equal;

void load_top_wall(core::Scene& sc, double mass_grains, double load_weights, double load_newton,
                   double k_si);

TEST(DemWalls, RestartIsBitExactAndThreadsReproduce) {
  for (const char* integ : {"verlet", "dopri5"}) {
    core::Scene sc = walls_scene(250, 0.4, 8.0, 0.2);
    sc.dem.tangential_model = "mindlin";
    sc.dem.mu = 0.4;
    sc.dem.integrator = integ;
    sc.body_force = core::UniformGravity{Vec3(0.0, 0.0, -9.81)};
    const auto a = testing::expect_restart_bit_exact(sc, 2000, 3000, integ);
    EXPECT_GT(a->counters().wall_collisions, 20) << integ;
    {  // the same with a loaded, spring-driven top wall (its state is in the restart data)
      core::Scene loaded = sc;
      const core::UnitSystem u = core::reduced_units(sc);
      load_top_wall(loaded, 50.0, 1.0, 0.0, 50.0 * 400.0 * u.mass / (u.time * u.time));
      (void)testing::expect_restart_bit_exact(loaded, 2000, 3000, std::string(integ) + " loaded");
    }
    const double t2 = a->time();
    if (std::string(integ) != "verlet") continue;
    sc.dem.threads = 2;
    auto p = make_engine(sc, 11), q = make_engine(sc, 11);
    p->advance_to(t2);
    q->advance_to(t2);
    EXPECT_TRUE(bitwise_equal(p->state(), q->state()));
    double dmax = 0.0;
    for (std::size_t i = 0; i < p->state().size(); ++i)
      dmax = std::max(dmax, (p->state().x[i] - a->state().x[i]).norm());
    EXPECT_LT(dmax, 1e-6);  // another summation order: rounding only
    // Two threads with a loaded top wall (member 0 moves it between the team's barriers).
    core::Scene loaded = sc;
    const core::UnitSystem u = core::reduced_units(sc);
    load_top_wall(loaded, 50.0, 1.0, 0.0, 50.0 * 400.0 * u.mass / (u.time * u.time));
    auto l1 = make_engine(loaded, 11), l2 = make_engine(loaded, 11);
    l1->advance_to(t2);
    l2->advance_to(t2);
    EXPECT_TRUE(bitwise_equal(l1->state(), l2->state()));
  }
}

TEST(DemWalls, ForceKernelsGiveTheSameTrajectory) {
  // Velocity Verlet's force loops (GRANULAR_DEM_KERNEL; DemEngine.ForceKernelsAgree without
  // walls): between walls every grain's wall contacts and weight join its sums after its pairs,
  // in the same order whichever loop runs, so a frictional bed under a loaded, spring-driven top
  // wall on 2 threads runs the same bits with each.
  core::Scene sc = walls_scene(250, 0.4, 8.0, 0.2);
  sc.dem.tangential_model = "mindlin";
  sc.dem.mu = 0.4;
  sc.dem.threads = 2;
  sc.body_force = core::UniformGravity{Vec3(0.0, 0.0, -9.81)};
  const core::UnitSystem u = core::reduced_units(sc);
  load_top_wall(sc, 50.0, 1.0, 0.0, 50.0 * 400.0 * u.mass / (u.time * u.time));
  std::vector<const char*> kernels = {"pairwise", "portable"};
  if (contact::verlet_lanes_avx2_available()) kernels.push_back("avx2");
  std::vector<core::ParticleState> states;
  std::vector<std::int64_t> wall_hits;
  for (const char* k : kernels) {
    ::setenv("GRANULAR_DEM_KERNEL", k, 1);
    auto e = make_engine(sc, 11);
    ::unsetenv("GRANULAR_DEM_KERNEL");
    e->advance_to(2500 * dynamic_cast<DemEngine&>(*e).time_step());
    states.push_back(e->state());
    wall_hits.push_back(e->counters().wall_collisions);
  }
  EXPECT_GT(wall_hits[0], 20);
  for (std::size_t k = 1; k < kernels.size(); ++k) {
    EXPECT_TRUE(bitwise_equal(states[k], states[0])) << kernels[k];
    EXPECT_EQ(wall_hits[k], wall_hits[0]) << kernels[k];
  }
}

TEST(DemWalls, AGrainDeepInAWallParticleStopsTheRunNamingIt) {
  // A handed-over state (initial.from) whose lowest grain is lowered until it sits 0.1 sigma
  // deep in the nearest wall particle of the bottom wall: the engine refuses it at once, naming
  // the grain, the wall particle and the state as the cause.
  core::Scene sc = walls_scene(100, 0.2, 8.0, 0.0);
  auto a = make_engine(sc, 4);
  core::ParticleState s = a->state();
  const auto walls = core::make_walls(sc);
  std::size_t i = 0;
  for (std::size_t j = 0; j < s.size(); ++j)
    if (s.x[j][2] < s.x[i][2]) i = j;
  const double lx = s.box.length[0], ly = s.box.length[1];
  auto lateral = [&](const Vec3& site) {
    double dx = site[0] - s.x[i][0], dy = site[1] - s.x[i][1];
    dx -= lx * std::round(dx / lx);
    dy -= ly * std::round(dy / ly);
    return std::hypot(dx, dy);
  };
  std::size_t k = 0;
  for (std::size_t q = 0; q < walls[0].sites.size(); ++q)
    if (lateral(walls[0].sites[q]) < lateral(walls[0].sites[k])) k = q;
  ASSERT_LT(lateral(walls[0].sites[k]), 0.8);
  s.x[i][2] = walls[0].sites[k][2] + std::sqrt(0.81 - std::pow(lateral(walls[0].sites[k]), 2));
  try {
    auto b = make_engine(sc, s);
    FAIL() << "no error";
  } catch (const core::SimulationError& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("particle " + std::to_string(i) + " and the bottom wall's wall particle " +
                     std::to_string(k)),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("initial state"), std::string::npos) << m;
  }
}

/// Records the top wall's pose and spring force after every step.
class TopWallLog final : public core::Observer {
 public:
  struct Row {
    double t, x, z, vx, vz, spring, contact_x, contact_z;
  };
  void on_wall_impulse(const core::WallImpulse& w) override {
    if (w.wall == 1)
      rows.push_back({w.t, w.position[0], w.position[2], w.wall_velocity[0], w.wall_velocity[2],
                      w.spring_force, w.impulse[0] / w.dt, w.impulse[2] / w.dt});
    else
      bottom_z.push_back(w.impulse[2] / w.dt);
  }
  std::vector<Row> rows;
  std::vector<double> bottom_z;
};

/// Makes the top wall of `sc` a loaded, spring-driven one (SI inputs).
void load_top_wall(core::Scene& sc, double mass_grains, double load_weights, double load_newton,
                   double k_si) {
  auto& w = std::get<core::Walls>(sc.boundary);
  w.top_drive = core::WallDrive::kLoad;
  w.top_mass = mass_grains * sc.particles.mass;
  w.top_load_weights = load_weights;
  w.top_load = load_newton;
  w.spring_constant = k_si;
}

TEST(DemWalls, LoadedWallWithoutContactsIsASpringMassOscillator) {
  // No grain touches the loaded top wall (the grains rest in one layer on the bottom wall, no
  // gravity) and its load is 0: dragged from rest by the motor at V0 through the spring, it
  // moves as x(t) = V0 t - (V0/omega) sin(omega t), omega = sqrt(K/M), at constant height. Both
  // integrators, at the run's dt (omega dt ~ 1e-4): measured error 2.6e-9 of V0/omega with
  // Verlet (its O((omega dt)^2) phase error; tolerance 1e-7), 5e-12 with Dormand-Prince.
  for (const char* integ : {"verlet", "dopri5"}) {
    core::Scene sc = walls_scene(50, 0.05, 16.0, 0.05);
    std::get<core::Walls>(sc.boundary).bottom_velocity = 0.0;
    sc.dem.integrator = integ;
    const core::UnitSystem u = core::reduced_units(sc);
    const double mass = 20.0, omega = 30.0;  // reduced: M = 20 m, period 0.21 time units
    load_top_wall(sc, mass, 0.0, 0.0, mass * omega * omega * u.mass / (u.time * u.time));
    auto a = make_engine(sc, 1);
    core::ParticleState s = a->state();
    const double lx = s.box.length[0], ly = s.box.length[1], lz = s.box.length[2];
    const int per_row = static_cast<int>(std::floor(lx / 1.2));
    ASSERT_GE(per_row * static_cast<int>(std::floor(ly / 1.2)), 50);
    for (std::size_t i = 0; i < s.size(); ++i) {
      const int ix = static_cast<int>(i) % per_row, iy = static_cast<int>(i) / per_row;
      s.x[i] = Vec3(-0.5 * lx + 0.6 + 1.2 * ix, -0.5 * ly + 0.6 + 1.2 * iy, -0.5 * lz + 1.3);
      s.v[i] = Vec3::Zero();
    }
    auto e = make_engine(sc, s);
    TopWallLog log;
    e->add_observer(&log);
    const double v0 = 0.05 * u.time / u.length;
    e->advance_to(0.3);
    ASSERT_GT(log.rows.size(), 1000u) << integ;
    double worst = 0.0;
    for (const auto& r : log.rows) {
      const double exact = v0 * r.t - v0 / omega * std::sin(omega * r.t);
      worst = std::max(worst, std::abs(r.x - exact) / (v0 / omega));
      EXPECT_EQ(r.z, 0.0);
      EXPECT_EQ(r.contact_z, 0.0);
    }
    EXPECT_LT(worst, 1e-7) << integ;
    const auto& last = log.rows.back();
    const double stretch = v0 / omega * std::sin(omega * last.t);  // x_motor - x
    EXPECT_NEAR(last.spring / (mass * omega * omega * stretch), 1.0, 1e-6) << integ;
  }
}

TEST(DemWalls, LoadedWallRestsOnTheBedAndTheBottomCarriesLoadAndWeight) {
  // Static balance: a top wall of 50 grain masses under a load W = 3 N m g (the paper's), its
  // motor at rest, settles on a bed of 200 grains (e = 0.5). Over the last third of the run the
  // bottom wall carries W + N m g and the grains push the top wall up with W, and the spring
  // holds the wall against the grains' push along x (measured within 7e-6 of W: the residual
  // motion of the settled bed; tolerance 1e-3).
  core::Scene sc = walls_scene(200, 0.25, 14.0, 0.0);
  sc.body_force = core::UniformGravity{Vec3(0.0, 0.0, -9.81)};
  const core::UnitSystem u = core::reduced_units(sc);
  load_top_wall(sc, 50.0, 3.0, 0.0, 50.0 * 400.0 * u.mass / (u.time * u.time));
  auto e = make_engine(sc, 2);
  TopWallLog log;
  e->add_observer(&log);
  const double g = 9.81 * u.time * u.time / u.length;
  const double t_end = 9.0 * std::sqrt(2.0 * 10.0 / g);
  e->advance_to(t_end);
  const double weight = 200.0 * g, load = 3.0 * weight;
  double top = 0.0, bottom = 0.0, balance_x = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 2 * log.rows.size() / 3; k < log.rows.size(); ++k, ++n) {
    top += log.rows[k].contact_z;
    bottom += log.bottom_z[k];
    balance_x += log.rows[k].spring + log.rows[k].contact_x;
  }
  const double m = static_cast<double>(n);
  EXPECT_NEAR(top / m / load, 1.0, 1e-3);  // the grains push the top wall up: +z on it
  EXPECT_NEAR(-bottom / m / (load + weight), 1.0, 1e-3);
  EXPECT_NEAR(balance_x / m / load, 0.0, 1e-3);
  EXPECT_LT(log.rows.back().z, -1.0);  // it came down onto the bed
}

TEST(DemWalls, LoadedWallConservesEnergyWithElasticFrictionlessContacts) {
  // e = 1, mu = 0, gravity, the motor at rest: the grains' kinetic and gravitational energy,
  // the contacts' elastic energy (walls included), the loaded wall's kinetic energy, the load's
  // potential W z and the spring's K (x_motor - x)^2 / 2 add up to a constant, to the Verlet
  // error at the run's dt: measured 1.3e-5 of the initial kinetic energy over 40000 steps, in
  // which the wall falls 3.2 sigma onto the gas and W z alone changes by five times that energy.
  core::Scene sc = elastic_gas_under_gravity();
  const core::UnitSystem u = core::reduced_units(sc);
  const double mass = 30.0, k = 30.0 * 400.0;  // reduced: period 0.31 time units
  load_top_wall(sc, mass, 0.5, 0.0, k * u.mass / (u.time * u.time));
  auto e = make_engine(sc, 6);
  auto& d = dynamic_cast<DemEngine&>(*e);
  TopWallLog log;
  e->add_observer(&log);
  const double g = 9.81 * u.time * u.time / u.length;
  const double load = 0.5 * 150.0 * g;
  const double x0 = e->state().box.wall_shift_x[1];
  auto energy = [&](double x, double z, double vx, double vz) {
    return grain_energy(*e, g) + 0.5 * mass * (vx * vx + vz * vz) + load * z +
           0.5 * k * (x0 - x) * (x0 - x);
  };
  double kinetic0 = 0.0;
  for (const auto& v : e->state().v) kinetic0 += 0.5 * v.squaredNorm();
  const double e0 = energy(x0, 0.0, 0.0, 0.0);
  e->advance_to(40000 * d.time_step());
  const auto& last = log.rows.back();
  ASSERT_NEAR(last.t, e->time(), 1e-9);  // the last step (advance_to snaps the clock)
  EXPECT_LT(last.z, -1.0);  // it came down onto the gas
  EXPECT_GT(e->counters().wall_collisions, 100);
  EXPECT_NEAR((energy(last.x, last.z, last.vx, last.vz) - e0) / kinetic0, 0.0, 1e-4);
}

}  // namespace
}  // namespace granular::dem
