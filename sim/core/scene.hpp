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
/// which either partner collided less than `tc` seconds before is treated as elastic (e = 1).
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
using Boundary = std::variant<Periodic, LeesEdwards>;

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
  double progress_interval_s = 2.0;  ///< wall-clock seconds between progress lines on stderr
  int block_count = 20;              ///< blocks for block-averaged standard errors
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

  /// Shear rate gamma_dot [1/s], 0 when the boundary does not shear.
  [[nodiscard]] double shear_rate() const;
  /// Box edge lengths [m] from N, sigma, phi and box_aspect.
  [[nodiscard]] Vec3 box_lengths() const;
};

/// Throws granular::core::SceneError naming the key, value and allowed range on the first
/// violated constraint; returns normally for a valid scene.
void validate(const Scene& scene);

}  // namespace granular::core
