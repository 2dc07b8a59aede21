#pragma once
/// @file scene.hpp
/// The Scene: immutable, validated description of one simulation (what physics terms exist, the
/// particles, the run). It does no computation; engines are built from it once (make_engine).
///
/// Units: every dimensional field of a Scene is SI (m, kg, s). The scene *file* carries explicit
/// units ("4.8 mm", "2 1/s"); sim/io/scene_file.cpp converts them. Engines work internally in
/// reduced units (length sigma, mass m, time 1/shear_rate) and report dimensionless quantities.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "sim/core/dem_params.hpp"
#include "sim/core/vec.hpp"

namespace granular::core {

/// Schema version of the scene file format; the reader rejects other versions.
inline constexpr int kSceneSchemaVersion = 1;

enum class EngineKind { kEdmd, kDem };

/// Monodisperse spheres, optionally carrying a colour label (species) for mixing studies.
struct ParticleSpec {
  std::int64_t count = 0;          ///< number of free particles N
  double diameter = 0.0;           ///< sigma [m]
  double density = 0.0;            ///< rho_p [kg/m^3]
  double mass = 0.0;               ///< m = rho_p pi sigma^3 / 6 [kg] (derived when density is given)
  double kappa = 0.4;              ///< I = kappa m sigma^2 / 4 (2/5: uniform solid sphere)
  double solid_fraction = 0.0;     ///< phi = N pi sigma^3 / (6 V)
  std::array<double, 3> box_aspect = {1.0, 1.0, 1.0};  ///< Lx : Ly : Lz
  std::vector<std::string> species = {"light", "dark"};  ///< labels; index = species id
};

// ---- normal restitution ------------------------------------------------------------------
/// Constant coefficient of normal restitution e.
struct ConstantRestitution {
  double e = 1.0;
};
/// Impact-velocity dependent restitution, paper Eq. 2: e(Vn) = 1 - (1 - e0)(Vn/V0)^(1/5),
/// clamped to [0, 1].
struct ImpactVelocityRestitution {
  double e0 = 1.0;
  double v0 = 0.5;  ///< [m/s]; the paper's fit Vn/V0 = 2 Vn means V0 = 0.5 m/s
};
using Restitution = std::variant<ConstantRestitution, ImpactVelocityRestitution>;

// ---- tangential interaction (EDMD) --------------------------------------------------------
/// Smooth spheres: no tangential impulse, spins never change (beta = -1).
struct Smooth {};
/// Rough spheres, Walton / Lun & Bent three-parameter rule (paper Eqs. 4-7):
/// beta = min(beta0, -1 + mu (1+e)(1+1/kappa) |Vn|/|Vt|).
struct RoughWalton {
  double mu = 0.0;
  double beta0 = -1.0;
};
using Tangential = std::variant<Smooth, RoughWalton>;

/// Regularisation of inelastic collapse (Luding & McNamara 1998, "TC model"): a collision in
/// which either partner collided less than `tc` seconds before is treated as elastic and
/// frictionless (e = 1, no tangential impulse), so that it conserves energy; a grain-wall
/// collision is judged by the grain's previous collision.
/// tc = 0 disables it. Independently of tc, the EDMD engine aborts with a diagnostic when time
/// stops advancing (collapse detected), see edmd::Engine.
struct CollapseGuard {
  double tc = 0.0;  ///< [s]
};

// ---- boundaries --------------------------------------------------------------------------
/// Fully periodic box, no shear (homogeneous cooling, equilibrium).
struct Periodic {};
/// Lees-Edwards boundaries for unbounded simple shear u = shear_rate * z e_x: the images across
/// z = +-Lz/2 are shifted by +-shear_rate*Lz*t along x, and their x velocity by +-shear_rate*Lz.
struct LeesEdwards {
  double shear_rate = 0.0;  ///< gamma_dot [1/s]
};
/// Two rough walls of wall particles at z = -+Lz/2 (the paper's Sec. IV; geometry in
/// core/walls.hpp), moving along x at their own speeds; periodic in x and y only. The apparent
/// shear rate is (top_velocity - bottom_velocity) / Lz, and the reduced units use it.
///
/// Solid fraction: ParticleSpec::solid_fraction counts the wall particles' hemispheres inside
/// the gap, as the paper's phi does: phi = (N pi sigma^3/6 + V_w) / (Lx Ly Lz), with V_w the
/// volume of the hemispheres of both walls (pi sigma_w^3/12 each, one site per spacing^2 of
/// wall area). Scene::box_lengths() solves that for the box; the site count of a wall is
/// rounded to whole sites per edge, so the run reports the exact phi of its box.
/// How the top wall moves: at a fixed speed, or (DEM only) as a rigid body under a constant load
/// W along -z, free in z, and dragged along x through a spring of constant K by a motor at
/// top_velocity (the paper's Sec. IV B: x_motor = V0 t, spring force K (x_motor - x_wall)).
enum class WallDrive { kVelocity, kLoad };

struct Walls {
  double bottom_velocity = 0.0;  ///< [m/s] along x
  double top_velocity = 0.0;     ///< [m/s] along x; >= bottom_velocity (the motor's, when loaded)
  double gap = 0.0;              ///< Lz [m]; 0: from N, phi and box_aspect
  double diameter = 0.0;         ///< sigma_w [m]
  double spacing = 0.0;          ///< a, nominal site spacing [m]
  double jitter_xy = 0.0;        ///< largest in-plane site displacement [m]
  double jitter_z = 0.0;         ///< largest site displacement towards the interior [m]
  WallDrive top_drive = WallDrive::kVelocity;
  double top_mass = 0.0;         ///< loaded wall: its mass [kg] (> 0)
  double top_load = 0.0;         ///< loaded wall: W [N], pressing on the grains (its weight included)
  double top_load_weights = 0.0; ///< or W as a multiple of the grains' weight N m g (paper: 3.0)
  double spring_constant = 0.0;  ///< loaded wall: K [N/m] of the motor's spring (> 0)
  [[nodiscard]] bool top_loaded() const { return top_drive == WallDrive::kLoad; }
};
using Boundary = std::variant<Periodic, LeesEdwards, Walls>;

// ---- body force --------------------------------------------------------------------------
struct NoGravity {};
struct UniformGravity {
  Vec3 g = Vec3::Zero();  ///< [m/s^2]
};
using BodyForce = std::variant<NoGravity, UniformGravity>;

// ---- initial state -----------------------------------------------------------------------
enum class Placement {
  kFccMelt,  ///< FCC lattice sites (random subset), then an elastic melt stage; phi <= 0.74 N/M
  kRandom,   ///< random sequential addition; phi <= ~0.30 in practice
  kRandomDense,  ///< random points, overlaps removed by a soft-sphere quench (packing.hpp);
                 ///< phi <= 0.63, an amorphous start for dense and bounded scenes
};
enum class VelocityInit {
  kPaperShear,  ///< v_x = gamma_dot z + noise * gamma_dot * Lz * U(-1/2,1/2), v_y = v_z = 0 (Sec. III)
  kMaxwell,     ///< Maxwellian at `temperature`, zero total momentum
};
enum class Colouring {
  kHalves,  ///< species 0 ("light") in the upper half z > 0, species 1 below (mixing runs)
  kSingle,  ///< all species 0
};
struct InitialState {
  Placement placement = Placement::kFccMelt;
  double melt_collisions_per_particle = 20.0;  ///< elastic melt stage length (FCC only)
  VelocityInit velocity = VelocityInit::kPaperShear;
  double noise = 0.08;        ///< paper: small random part of order 0.08 gamma_dot Lz
  double temperature = 0.0;   ///< theta = <C^2>/3 [m^2/s^2] for kMaxwell
  Colouring colouring = Colouring::kHalves;
  /// Start from another run's final state: the path of its checkpoint.h5, or a state written by
  /// another code, an extended XYZ file (.xyz, .extxyz) or a LAMMPS data file (.data, .lmp)
  /// (io/handover.hpp); empty for a new state built from the keys above, which are then not used.
  std::string from;
  /// Units of an extended XYZ or LAMMPS file: kReduced (sigma and the scene's time unit, unless
  /// the file states length_unit / time_unit as the toolkit's export does) or kSi (m, s).
  enum class FileUnits { kReduced, kSi } from_units = FileUnits::kReduced;
};

// ---- run control -------------------------------------------------------------------------
struct RunSpec {
  double duration = 0.0;        ///< production length [s] (0 = unlimited, then max_events rules)
  double equilibration = 0.0;   ///< discarded transient before production [s]
  std::int64_t max_events = 0;  ///< hard cap on processed events (0 = none)
  double collisions_per_particle = 0.0;  ///< alternative stop: production collisions per particle
};

struct OutputSpec {
  double sample_interval = 0.0;      ///< observable sampling period [s] (0: engine default)
  double snapshot_interval = 0.0;    ///< H5MD trajectory frames [s] (0 = only the final frame)
  double checkpoint_interval = 0.0;  ///< checkpoint period [s] (0 = only at the end / SIGINT)
  double wall_stress_interval = 0.0; ///< bin of the wall-stress signal [s] (0: sample interval)
  double progress_interval_s = 2.0;  ///< wall-clock seconds between progress lines on stderr
  int block_count = 128;  ///< finest blocks the streaming averagers keep (128 to 255 of them)
};

/// The complete description of one run.
struct Scene {
  int version = kSceneSchemaVersion;
  EngineKind engine = EngineKind::kEdmd;
  ParticleSpec particles;
  Restitution restitution = ConstantRestitution{};
  Tangential tangential = Smooth{};
  CollapseGuard collapse;
  Boundary boundary = Periodic{};
  BodyForce body_force = NoGravity{};
  InitialState initial;
  RunSpec run;
  OutputSpec output;
  DemParams dem;
  std::uint64_t seed = 1;
  std::string name;         ///< free text
  std::string source_text;  ///< the resolved scene as TOML (after --set overrides)

  /// Shear rate gamma_dot [1/s], 0 when the boundary does not shear (between walls: the
  /// apparent rate, wall speed difference over the gap).
  [[nodiscard]] double shear_rate() const;
  /// Box edge lengths [m] from N, sigma, phi and box_aspect (between walls: phi counts the
  /// wall layers, and a given gap fixes Lz; see Walls).
  [[nodiscard]] Vec3 box_lengths() const;
  /// True between walls (boundary Walls).
  [[nodiscard]] bool bounded() const { return std::holds_alternative<Walls>(boundary); }
  /// Gravity [m/s^2] (zero without a body force).
  [[nodiscard]] Vec3 gravity() const;
};

/// Allowed ranges of the scene inputs that have no natural bound, shared by the scene-file
/// reader (which checks the *_strain spellings) and validate(). Each bound is generous for
/// granular matter but finite, so that no value can make a run silently wrong or endless.
namespace limits {
/// Grain diameter [m]: colloids to boulders.
inline constexpr double kMinDiameter = 1e-9;
inline constexpr double kMaxDiameter = 1e3;
/// Material density [kg/m^3]: aerogels to beyond osmium.
inline constexpr double kMinDensity = 1e-3;
inline constexpr double kMaxDensity = 1e6;
/// Solid fraction: below 1e-4 the box edge exceeds ~20 sigma N^(1/3) and the cell lists of the
/// engines become mostly empty memory without changing the (free-molecular) physics.
inline constexpr double kMinSolidFraction = 1e-4;
/// Largest ratio of two box_aspect entries (a box 1000 cells long in one direction is a
/// quasi one-dimensional system the engines' cell grids are not built for).
inline constexpr double kMaxBoxAspectRatio = 1e3;
/// Shear rate [1/s]: granular flows reach O(1e3) 1/s; beyond 1e6 the reduced time unit would be
/// below a microsecond and the DEM contact times, in that unit, out of any resolvable range.
inline constexpr double kMinShearRate = 1e-6;
inline constexpr double kMaxShearRate = 1e6;
/// Reference speed V0 of the impact-velocity restitution law [m/s].
inline constexpr double kMinSpeed = 1e-6;
inline constexpr double kMaxSpeed = 1e4;
/// Rough-sphere friction coefficient: measured values are below ~1.5; beyond 10 the Walton rule
/// is at its sticking limit beta0 for every impact angle that matters.
inline constexpr double kMaxFriction = 10.0;
/// TC-model window in time units (1/gamma_dot, or sigma/sqrt(theta) unsheared): a window as
/// long as the time unit would make nearly every collision elastic.
inline constexpr double kMaxCollapseWindow = 1.0;
/// Initial noise, a fraction of gamma_dot Lz / 2: the paper uses 0.08. At 10 the random part is
/// ten times the whole shear velocity difference; far beyond it the initial temperature is so
/// large that cooling it down costs more collisions than the run itself.
inline constexpr double kMaxNoise = 10.0;
/// Elastic melt stage [collisions per particle]: the lattice is disordered after ~10; 1e4 keeps
/// the stage below the cost of a long production run.
inline constexpr double kMaxMeltCollisions = 1e4;
/// Densest initial.placement = "random_dense" (the quench jams near 0.64).
inline constexpr double kMaxRandomDense = 0.63;
/// Initial temperature theta [m^2/s^2]: thermal speeds up to 1e4 m/s.
inline constexpr double kMaxTemperature = 1e8;
/// Any run length or output interval, in time units (1/gamma_dot, or sigma/sqrt(theta)): the
/// paper's runs are O(100) strain units; 1e6 also bounds the default sampling (every 0.1 time
/// units) to 1e7 samples held in memory.
inline constexpr double kMaxRunLength = 1e6;
/// Smallest nonzero sample interval, in time units, and most samples a run may request: far
/// below one collision time per sample, and the sample series are held in memory.
inline constexpr double kMinSampleInterval = 1e-6;
inline constexpr double kMaxSamples = 1e7;
/// Production stop by collisions per particle: 1e7 is far beyond any converged average.
inline constexpr double kMaxCollisionsPerParticle = 1e7;
/// Gravity [m/s^2]: up to 1e4 g (centrifuges).
inline constexpr double kMaxGravity = 1e5;
/// Wall speeds [m/s].
inline constexpr double kMaxWallSpeed = 1e4;
/// Largest in-plane spacing of wall particles, in particle diameters: beyond it the wall is a
/// flat backstop with a few bumps, which the engines can run but nobody means.
inline constexpr double kMaxWallSpacing = 10.0;
/// Wall-clock seconds between progress lines.
inline constexpr double kMaxProgressInterval = 1e6;
}  // namespace limits

/// Throws granular::core::SceneError naming the key, value and allowed range on the first
/// violated constraint; returns normally for a valid scene.
void validate(const Scene& scene);

/// The part of validate() that the scene parser needs before it converts durations given in
/// strain units (the apparent shear rate follows from them): both wall speeds within
/// limits::kMaxWallSpeed, top >= bottom, and a given gap (> 0) of 4 to 1e5 diameters `sigma`.
void validate_wall_motion(const Walls& w, double sigma);

}  // namespace granular::core
