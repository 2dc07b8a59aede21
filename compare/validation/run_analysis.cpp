#include "compare/validation/run_analysis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "sim/core/engine.hpp"
#include "sim/core/error.hpp"
#include "sim/core/observables/block_averager.hpp"
#include "sim/core/observables/bond_order.hpp"
#include "sim/core/observables/displacement.hpp"
#include "sim/core/observables/free_times.hpp"
#include "sim/core/observables/layer_profiles.hpp"
#include "sim/core/observables/least_squares.hpp"
#include "sim/core/observables/mixing.hpp"
#include "sim/core/observables/structure_factor.hpp"
#include "sim/core/observables/velocity_pdf.hpp"
#include "sim/core/observables/shear_band.hpp"
#include "sim/core/observables/stick_slip.hpp"
#include "sim/core/observables/wall_stress.hpp"
#include "sim/core/walls.hpp"
#include "sim/dem/clusters.hpp"
#include "theory/diffusion.hpp"
#include "theory/drift_diffusion.hpp"
#include "theory/radial_distribution.hpp"
#include "compare/signal_json.hpp"
#include "compare/validation/json_number.hpp"

namespace granular::compare::validation {
namespace {

namespace obs = core::observables;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();


json measurement(double value, double error, const std::string& note = "") {
  json m = {{"value", num(value)}, {"error", num(error)}};
  if (!note.empty()) m["note"] = note;
  return m;
}

json estimates(const std::vector<obs::Estimate>& v) {
  json mean = json::array(), err = json::array();
  for (const auto& e : v) {
    mean.push_back(num(e.mean));
    err.push_back(num(e.error));
  }
  return {{"mean", mean}, {"error", err}};
}

json pdf_json(const obs::Pdf& p) {
  json c = json::array(), d = json::array(), e = json::array();
  for (std::size_t k = 0; k < p.density.size(); ++k) {
    if (p.counts[k] == 0) continue;
    c.push_back(p.centres[k]);
    d.push_back(p.density[k]);
    e.push_back(p.error[k]);
  }
  return {{"centres", c}, {"density", d}, {"error", e}, {"total", p.total}};
}

core::Box reduced_box(const core::Scene& s) {
  core::Box b;
  b.length = s.box_lengths() / s.particles.diameter;
  b.shear_rate = s.shear_rate() > 0.0 ? 1.0 : 0.0;
  b.bounded = s.bounded();
  return b;
}

template <class T>
std::vector<T> thin(const std::vector<T>& v, std::size_t max_points) {
  if (v.size() <= max_points) return v;
  std::vector<T> out;
  const double step = static_cast<double>(v.size() - 1) / static_cast<double>(max_points - 1);
  for (std::size_t k = 0; k < max_points; ++k)
    out.push_back(v[static_cast<std::size_t>(std::llround(step * static_cast<double>(k)))]);
  return out;
}

}  // namespace

namespace {
/// Histogram of the grains' centre heights over the production samples, as a solid fraction
/// n(z) pi sigma^3 / 6 (n the centre number density). Unlike the sliced-volume profile it keeps
/// the spikes of layers much thinner than a grain (Fig. 12).
class CentreDensityObserver : public core::Observer {
 public:
  CentreDensityObserver(double lz, double area, double width)
      : lz_(lz), area_(area), bins_(static_cast<std::size_t>(std::ceil(lz / width))),
        counts_(bins_, 0) {}
  void on_sample(const core::Sample& s) override {
    if (!s.production) return;
    ++samples_;
    const auto last = static_cast<std::ptrdiff_t>(bins_) - 1;
    for (const auto& x : s.state.x) {
      const auto b = static_cast<std::ptrdiff_t>(
          std::floor((x[core::kGradient] / lz_ + 0.5) * static_cast<double>(bins_)));
      ++counts_[static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(b, 0, last))];
    }
  }
  [[nodiscard]] json result() const {
    std::vector<double> z(bins_), phi(bins_);
    const double dz = lz_ / static_cast<double>(bins_);
    for (std::size_t b = 0; b < bins_; ++b) {
      z[b] = -0.5 * lz_ + (static_cast<double>(b) + 0.5) * dz;
      phi[b] = samples_ == 0 ? kNaN
                             : static_cast<double>(counts_[b]) / static_cast<double>(samples_) /
                                   (area_ * dz) * M_PI / 6.0;
    }
    return {{"z", z}, {"lz", lz_}, {"samples", samples_}, {"centre_solid_fraction", phi}};
  }

 private:
  double lz_, area_;
  std::size_t bins_;
  std::vector<std::uint64_t> counts_;
  std::size_t samples_ = 0;
};

/// DEM runs (Fig. 9): the clusters of particles in contact at each production sample
/// (dem::ClusterObserver: their size distribution, mean shape and per-sample means, whose
/// blocking analysis gives the errors).
class ProductionClusters : public core::Observer {
 public:
  void on_sample(const core::Sample& s) override {
    if (s.production) clusters_.on_sample(s);
  }
  [[nodiscard]] const dem::ClusterObserver& clusters() const { return clusters_; }

 private:
  dem::ClusterObserver clusters_;
};

/// Between walls: the wall-stress signal from t = 0, equilibration included (the paper's P*(t)
/// of Figs. 10 and 14 shows the approach to the steady state), and the grains' final (y, z)
/// positions for the yz projections of Figs. 12 and 14.
class WallSignalObserver : public core::Observer {
 public:
  /// @param k_v0  a loaded, spring-driven top wall's loading rate K V0 as a stress rate (in the
  ///               spring_star series' units per time unit); 0 for walls at fixed speeds
  WallSignalObserver(double bin, double area, double k_v0)
      : stress_(bin, area, 0.0, k_v0 > 0.0), k_v0_(k_v0) {}
  void on_collision(const core::CollisionRecord& c) override { stress_.on_collision(c); }
  void on_wall_impulse(const core::WallImpulse& w) override { stress_.on_wall_impulse(w); }
  void on_sample(const core::Sample& s) override { stress_.close_bins_until(s.state.time); }
  void on_finish(const core::Sample& s) override {
    stress_.close_bins_until(s.state.time);
    final_yz_.clear();
    final_yz_.reserve(s.state.size());
    for (const auto& x : s.state.x) final_yz_.push_back({x[1], x[core::kGradient]});
  }
  /// The normal and shear stress of both walls, averaged over groups of adjacent bins so that at
  /// most `max_points` remain, and the final projection (positions to 1e-3 sigma).
  [[nodiscard]] json signal(std::size_t max_points) const {
    const auto& series = stress_.series();
    const std::size_t n = series.at("t").size();
    const std::size_t group = std::max<std::size_t>(1, (n + max_points - 1) / max_points);
    json j = {{"bin", stress_.bin() * static_cast<double>(group)}};
    for (const char* k :
         {"t", "P_zz_bottom", "P_zz_top", "P_xz_bottom", "P_xz_top", "spring_star"}) {
      if (series.count(k) == 0) continue;  // spring_star: a loaded top wall only
      const auto& v = series.at(k);
      std::vector<double> out;
      for (std::size_t a = 0; a + group <= n; a += group) {
        double sum = 0.0;
        for (std::size_t b = a; b < a + group; ++b) sum += v[b];
        out.push_back(sum / static_cast<double>(group));
      }
      j[k] = out;
    }
    if (k_v0_ > 0.0 && n >= 3) {
      // The stick-slip phases of the spring force, at the bins' full resolution.
      const auto ph = core::observables::stick_slip_phases(series.at("t"), series.at("spring_star"), k_v0_);
      j["slip_start"] = ph.slip_start;
      j["slip_end"] = ph.slip_end;
      j["slip_drop"] = ph.drop;
    }
    return j;
  }
  /// The production part of the top wall's P*_zz (bins ending after `start`), unaveraged.
  [[nodiscard]] std::vector<double> top_normal_stress(double start, double* first_time) const {
    const auto& t = stress_.series().at("t");
    const auto& p = stress_.series().at("P_zz_top");
    std::vector<double> out;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] - 0.5 * stress_.bin() >= start - 1e-9 * std::max(1.0, start)) {
        if (out.empty()) *first_time = t[k];
        out.push_back(p[k]);
      }
    return out;
  }
  [[nodiscard]] double bin() const { return stress_.bin(); }
  [[nodiscard]] json projection() const {
    std::vector<double> y, z;
    for (const auto& p : final_yz_) {
      y.push_back(std::round(p[0] * 1e3) * 1e-3);
      z.push_back(std::round(p[1] * 1e3) * 1e-3);
    }
    return {{"y", y}, {"z", z}};
  }

 private:
  core::observables::WallStress stress_;
  double k_v0_ = 0.0;
  std::vector<std::array<double, 2>> final_yz_;
};

}  // namespace

struct RunAnalysis::Impl {
  core::Scene scene;
  AnalysisSettings settings;
  core::Box box;
  double dt_sample = 0.0;
  double t_eq = 0.0;
  double t_prod = 0.0;
  std::unique_ptr<obs::LayerProfileObserver> profiles;
  std::unique_ptr<obs::VelocityPdfObserver> pdfs;
  std::unique_ptr<obs::BondOrderObserver> bonds;
  std::unique_ptr<obs::MsdObserver> msd;
  std::unique_ptr<obs::MixingObserver> mixing;
  std::unique_ptr<obs::FreeTimeObserver> free_times;
  std::unique_ptr<obs::StructureFactorObserver> structure;
  std::unique_ptr<CentreDensityObserver> centres;  ///< between walls only
  std::unique_ptr<WallSignalObserver> wall_signal;  ///< between walls only
  std::unique_ptr<ProductionClusters> clusters;     ///< DEM only
  obs::FreeTimeOptions free_time_options;
};

namespace {
/// Between walls: Q6 is also measured in the bottom, central and top third of the gap.
constexpr const char* kThirds[3] = {"bottom", "centre", "top"};
/// Between walls, the tracers of the MSD are the grains of the central slab |Z*| < 0.1 at each
/// time origin (seed Sec. IV A), Z* = z / L_z.
constexpr double kTracerSlab = 0.1;
/// Between walls, the bond-order regions are the whole box, the three thirds, then the profile
/// layers (kFirstLayerRegion + k).
constexpr std::size_t kFirstLayerRegion = 4;
/// Fig. 20 a: the bed ends where the layers' V_x first reaches this fraction of the speed
/// difference across the gap (scanning up from the bottom wall).
constexpr double kBedVelocityFraction = 0.1;
/// A profile layer holds grains when its solid fraction exceeds this.
constexpr double kOccupiedLayer = 0.05;
/// S(k_z) modes up to k_z = 12 / sigma (the first peak of layers ~ 2 pi / 0.9 = 7).
constexpr double kStructureKMax = 12.0;
/// The first S(k_z) peak is searched in 4 < k_z sigma < 10.
constexpr double kPeakKLo = 4.0, kPeakKHi = 10.0;
/// Bins of the centre-density profile between walls [sigma].
constexpr double kCentreBin = 0.05;
/// The wall-stress PDF's bins and the Morlet map's periods and time columns in a run record.
constexpr std::size_t kSignalPdfBins = 40;
constexpr std::size_t kCwtPeriods = 48;
constexpr std::size_t kCwtTimes = 400;
/// The wall-stress signal of a run record keeps at most this many (averaged) bins.
constexpr std::size_t kWallSignalPoints = 1500;
}  // namespace

RunAnalysis::RunAnalysis(const core::Scene& scene, AnalysisSettings settings)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.scene = scene;
  m.settings = settings;
  m.box = reduced_box(scene);
  m.dt_sample = core::sample_interval(scene);
  const core::UnitSystem u = core::reduced_units(scene);
  m.t_eq = scene.run.equilibration / u.time;
  m.t_prod = scene.run.duration / u.time;
  const double shear = m.box.shear_rate;

  obs::LayerProfileOptions lp;
  lp.grid = obs::LayerGrid::from_box(m.box, settings.layers);
  lp.kappa = scene.particles.kappa;
  lp.diameter = 1.0;
  lp.affine_shear_rate = shear;
  m.profiles = std::make_unique<obs::LayerProfileObserver>(lp);

  obs::VelocityPdfOptions vp;
  vp.grid = lp.grid;
  vp.affine_shear_rate = shear;
  vp.velocity_range = settings.velocity_range;
  vp.spin_range = settings.spin_range;
  vp.bins = settings.velocity_bins;
  m.pdfs = std::make_unique<obs::VelocityPdfObserver>(vp);

  obs::BondOrderOptions bo;
  bo.cutoff = settings.bond_cutoff;
  bo.degrees = {6};
  const double lz = m.box.length[core::kGradient];
  if (m.box.bounded) {
    for (int k = 0; k < 3; ++k) bo.slabs.push_back({lz * (k / 3.0 - 0.5), lz * ((k + 1) / 3.0 - 0.5)});
    // Then each profile layer, so that Q6 of the layers above the bed (found from the V_x
    // profile after the run, Fig. 20) can be pooled from them.
    for (std::size_t k = 0; k < lp.grid.count; ++k)
      bo.slabs.push_back({lp.grid.centre(k) - 0.5 * lp.grid.width(), lp.grid.centre(k) + 0.5 * lp.grid.width()});
  }
  m.bonds = std::make_unique<obs::BondOrderObserver>(bo);

  obs::MsdOptions mo;
  const auto prod_samples = static_cast<std::size_t>(std::max(0.0, m.t_prod / m.dt_sample));
  mo.max_lag = std::clamp<std::size_t>(
      static_cast<std::size_t>(settings.msd_lag_fraction * static_cast<double>(prod_samples)), 10,
      settings.msd_max_lag_cap);
  mo.origin_stride = std::max<std::size_t>(1, mo.max_lag / 25);
  if (m.box.bounded) {
    mo.tag_z_lo = -kTracerSlab * lz;
    mo.tag_z_hi = kTracerSlab * lz;
  }
  m.msd = std::make_unique<obs::MsdObserver>(mo);

  obs::MixingOptions mx;
  mx.grid = obs::LayerGrid::from_box(m.box, settings.mixing_layers);
  mx.geometry = m.box.bounded ? obs::MixingGeometry::kNoFluxWalls : obs::MixingGeometry::kPeriodic;
  m.mixing = std::make_unique<obs::MixingObserver>(mx);

  m.free_times = std::make_unique<obs::FreeTimeObserver>(m.free_time_options);

  obs::StructureFactorOptions sf;
  sf.m_max = static_cast<std::size_t>(std::ceil(kStructureKMax * lz / (2.0 * M_PI)));
  m.structure = std::make_unique<obs::StructureFactorObserver>(sf);
  if (m.box.bounded) {
    m.centres = std::make_unique<CentreDensityObserver>(
        lz, m.box.length[0] * m.box.length[1], kCentreBin);
    const double bin = scene.output.wall_stress_interval > 0.0
                           ? scene.output.wall_stress_interval / u.time
                           : m.dt_sample;
    m.wall_signal = std::make_unique<WallSignalObserver>(bin, m.box.length[0] * m.box.length[1],
                                                         core::spring_stress_rate(scene));
  }
  if (scene.engine == core::EngineKind::kDem) m.clusters = std::make_unique<ProductionClusters>();
}

RunAnalysis::~RunAnalysis() = default;

std::vector<core::Observer*> RunAnalysis::observers() {
  Impl& m = *impl_;
  std::vector<core::Observer*> out = {m.profiles.get(), m.pdfs.get(),       m.bonds.get(),
                                      m.msd.get(),      m.mixing.get(),     m.free_times.get(),
                                      m.structure.get()};
  if (m.centres) out.push_back(m.centres.get());
  if (m.wall_signal) out.push_back(m.wall_signal.get());
  if (m.clusters) out.push_back(m.clusters.get());
  return out;
}

namespace {

/// Fig. 20 a: the non-shearable bed on the bottom wall, the flowing layers over it, and Q6
/// sqrt(N_b) of the bonds in each (pooled per sample from the profile layers, then block-averaged
/// over the samples). Thicknesses in sigma: the bed from the bottom wall plane to the height where
/// V_x reaches kBedVelocityFraction of the speed difference, the flowing layers from there to the
/// top wall particles' lower surface (plane - sigma_w / 2; a loaded wall's plane at its mean
/// height, `top_z_mean`). Also flow_speed_max: the largest layer V_x over the speed difference,
/// among the layers that hold grains.
void bed_and_flowing_layers(std::span<const obs::BondOrderSample> bonds, const obs::LayerProfile& lp,
                            const std::vector<core::Wall>& walls, double top_z_mean, json& meas) {
  const auto& vx = lp.velocity[0];
  const double dv = walls[1].velocity_x - walls[0].velocity_x;
  {
    std::size_t best = vx.size();
    double u_best = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < vx.size(); ++k) {
      if (!(lp.solid_fraction[k].mean > kOccupiedLayer) || !std::isfinite(vx[k].mean)) continue;
      const double u = (vx[k].mean - walls[0].velocity_x) / dv;
      if (u > u_best) u_best = u, best = k;
    }
    if (best < vx.size())
      meas["flow_speed_max"] = measurement(
          u_best, std::abs(vx[best].error / dv),
          "largest layer V_x over the wall speed difference, at " +
              std::to_string(lp.z[best] - walls[0].plane_z) +
              " sigma above the bottom wall plane (layers with solid fraction > " +
              std::to_string(kOccupiedLayer) + ")");
    else
      meas["flow_speed_max"] = measurement(kNaN, kNaN, "no layer holds grains");
  }
  const auto onset = obs::shear_band_onset(lp.z, vx, walls[0].plane_z, walls[0].velocity_x,
                                           walls[1].velocity_x, kBedVelocityFraction);
  if (!onset) {
    for (const char* k : {"bed_thickness", "flowing_thickness", "Q6_sqrtNb_bed", "Q6_sqrtNb_flowing"})
      meas[k] = measurement(kNaN, kNaN, "no layer moves at 10 % of the wall speed difference: no flowing layers");
    return;
  }
  const std::string how = "V_x reaches " + std::to_string(kBedVelocityFraction) +
                          " of the wall speed difference at " +
                          std::to_string(onset->z - walls[0].plane_z) +
                          " sigma above the bottom wall plane (profile layers of " +
                          std::to_string(lp.z.size() > 1 ? lp.z[1] - lp.z[0] : 0.0) + " sigma)";
  meas["bed_thickness"] = measurement(onset->z - walls[0].plane_z, onset->error,
                                      "from the bottom wall plane; " + how);
  meas["flowing_thickness"] =
      measurement(top_z_mean - 0.5 * walls[1].diameter - onset->z, onset->error,
                  "to the top wall particles' lower surface (plane at " +
                      std::to_string(top_z_mean - walls[0].plane_z) + " sigma); " + how);
  std::vector<std::size_t> bed, flowing;
  for (std::size_t k = 0; k < lp.z.size(); ++k)
    (k < onset->layer ? bed : flowing).push_back(kFirstLayerRegion + k);
  const auto pooled = [&](const std::vector<std::size_t>& regions, const char* key, const char* what) {
    std::vector<double> q;
    double nb = 0.0;
    for (const auto& smp : bonds) {
      const obs::BondOrder b = obs::pooled_bond_order(smp, regions, 0, 1);
      if (b.bonds == 0) continue;
      q.push_back(b.q_sqrt_nb);
      nb += static_cast<double>(b.bonds);
    }
    if (q.empty()) {
      meas[key] = measurement(kNaN, kNaN, std::string("no bonds in the ") + what);
      return;
    }
    const obs::Estimate e = obs::blocking_estimate(q);
    meas[key] = measurement(e.mean, e.error,
                            std::string("bonds with midpoints in the ") + what + " (" +
                                std::to_string(regions.size()) + " profile layers), mean N_b = " +
                                std::to_string(nb / static_cast<double>(q.size())));
  };
  pooled(bed, "Q6_sqrtNb_bed", "bed below the onset");
  pooled(flowing, "Q6_sqrtNb_flowing", "flowing layers above the onset");
}

/// Linear interpolation of layer values (clamped beyond the first and last centre).
double interpolate(const std::vector<double>& zc, const std::vector<double>& v, double z) {
  if (z <= zc.front()) return v.front();
  if (z >= zc.back()) return v.back();
  const auto it = std::upper_bound(zc.begin(), zc.end(), z);
  const std::size_t k = static_cast<std::size_t>(it - zc.begin());
  const double w = (z - zc[k - 1]) / (zc[k] - zc[k - 1]);
  return (1.0 - w) * v[k - 1] + w * v[k];
}

/// Between walls: the light grains (species 0, the upper half at t = 0) spread by Eq. 25 with
/// no-flux walls at the grains' backstop contacts, thermal diffusion D_T = D and no stress drift,
/// on the production profiles: phi(z) and T*(z) of the layers, D*(z) the seed's lateral Enskog
/// value at the local phi, T_z* and e0 (CS g0). The light fraction (light over all grains, both
/// under Eq. 25) is compared with the measured one at the mixing samples nearest t* = 24 and 33
/// (the paper's Fig. 10 c).
json light_profiles_against_eq25(const core::Scene& scene, const core::Box& box,
                                 const obs::LayerProfile& lp, const obs::MixingSeries& ms,
                                 json& meas) {
  const std::size_t nl = lp.z.size();
  if (lp.samples == 0 || nl < 4 || ms.t.empty()) {
    meas["mixing_profile_rms"] = measurement(kNaN, kNaN, "no production profile or mixing samples");
    return {};
  }
  double e0 = 1.0;
  if (const auto* c = std::get_if<core::ConstantRestitution>(&scene.restitution)) e0 = c->e;
  if (const auto* iv = std::get_if<core::ImpactVelocityRestitution>(&scene.restitution)) e0 = iv->e0;
  const theory::RadialDistribution cs{};
  std::vector<double> zc(lp.z), phi(nl), temp(nl), diff(nl);
  for (std::size_t k = 0; k < nl; ++k) {
    phi[k] = lp.solid_fraction[k].mean;
    temp[k] = lp.temperature_mean[k].mean;
    diff[k] = theory::self_diffusion_lateral_seed(phi[k], e0, theory::g0(cs, phi[k]),
                                                  lp.temperature[2][k].mean);
  }
  const double lz = box.length[core::kGradient];
  const auto walls = core::make_walls(scene);
  theory::DriftDiffusionProblem pb;
  pb.z_min = walls.front().backstop_contact_z();
  pb.z_max = walls.back().backstop_contact_z();
  pb.cells = 240;
  pb.profiles.temperature = [&](double z) { return interpolate(zc, temp, z); };
  pb.profiles.diffusion = [&](double z) { return interpolate(zc, diff, z); };
  auto number_density = [&](double z) { return interpolate(zc, phi, z) * 6.0 / M_PI; };
  pb.initial_density = [&](double z) { return z > 0.0 ? number_density(z) : 0.0; };
  // The mixing samples nearest the paper's t* = 24 and 33.
  std::vector<std::size_t> picks;
  for (double target : {24.0, 33.0}) {
    std::size_t best = 0;
    for (std::size_t j = 1; j < ms.t.size(); ++j)
      if (std::abs(ms.t[j] - target) < std::abs(ms.t[best] - target)) best = j;
    if (std::abs(ms.t[best] - target) < 2.0 && ms.t[best] > 0.0) picks.push_back(best);
  }
  if (picks.empty()) {
    meas["mixing_profile_rms"] = measurement(kNaN, kNaN, "the run has no mixing samples near t* = 24, 33");
    return {};
  }
  for (std::size_t j : picks) pb.output_times.push_back(ms.t[j]);
  const theory::DriftDiffusionSolution sol = theory::solve_drift_diffusion(pb);
  // All grains under the same equation: the light fraction is light over all, so that the
  // model's own steady density (~ 1/T) and the measured phi(z) need not agree.
  theory::DriftDiffusionProblem all = pb;
  all.initial_density = number_density;
  const theory::DriftDiffusionSolution total = theory::solve_drift_diffusion(all);
  double worst = 0.0, noise = 0.0;
  json times = json::array();
  const double area = box.length[0] * box.length[1];
  for (std::size_t q = 0; q < picks.size(); ++q) {
    const auto& measured = ms.fraction[picks[q]];
    std::vector<double> theory_fraction(ms.z.size(), kNaN);
    double sum2 = 0.0, noise2 = 0.0;
    std::size_t count = 0;
    for (std::size_t l = 0; l < ms.z.size(); ++l) {
      const double z = ms.z[l];
      if (z < pb.z_min || z > pb.z_max || !std::isfinite(measured[l])) continue;
      theory_fraction[l] =
          interpolate(sol.z, sol.density[q], z) / interpolate(total.z, total.density[q], z);
      sum2 += std::pow(measured[l] - theory_fraction[l], 2);
      // Binomial scatter of a layer's measured fraction about the mean (grains per layer from
      // the local density).
      const double grains =
          std::max(1.0, number_density(z) * area * lz / static_cast<double>(ms.z.size()));
      noise2 += theory_fraction[l] * (1.0 - theory_fraction[l]) / grains;
      ++count;
    }
    const double rms = std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(count, 1)));
    const double noise_rms = std::sqrt(noise2 / static_cast<double>(std::max<std::size_t>(count, 1)));
    if (rms > worst) {
      worst = rms;
      noise = noise_rms;
    }
    times.push_back({{"t", ms.t[picks[q]]}, {"measured", measured}, {"theory", theory_fraction},
                     {"rms", rms}, {"binomial_rms", noise_rms}});
  }
  meas["mixing_profile_rms"] = measurement(
      worst, noise,
      "largest rms difference of the light fraction (measured - Eq. 25) over the layers at t* ~ 24 "
      "and 33; the error is the rms binomial scatter of the layer fractions");
  return {{"z", ms.z}, {"lz", lz}, {"times", times}, {"z_min", pb.z_min}, {"z_max", pb.z_max}};
}

}  // namespace

namespace {
/// Figs. 16-19: the PDF of the top wall's P*_zz over production with its Gaussian and exponential
/// fits, and its Morlet transform (periods from 4 bins to a third of production, times thinned
/// to at most kCwtTimes columns), in reduced time t*.
void signal_analysis(const WallSignalObserver& w, double t_eq, json& arrays) {
  double t0 = 0.0;
  const std::vector<double> p = w.top_normal_stress(t_eq, &t0);
  try {
    arrays["wall_stress_pdf"] = signal_pdf_json(obs::signal_pdf(p, kSignalPdfBins));
  } catch (const std::invalid_argument&) {
    // fewer than 2 bins, or a constant signal: no PDF
  }
  const double duration = w.bin() * static_cast<double>(p.size());
  if (p.size() < 32) return;
  obs::CwtOptions o;
  o.period_min = 4.0 * w.bin();
  o.period_max = duration / 3.0;
  o.periods = kCwtPeriods;
  const obs::CwtResult r = obs::morlet_cwt(p, w.bin(), t0, o);
  const std::size_t stride = column_stride(r.time.size(), kCwtTimes);
  arrays["wall_stress_cwt"] = {{"periods", r.period},
                               {"times", every(r.time, stride)},
                               {"modulus", modulus_map(r, stride)},
                               {"coi_period", every(r.coi, stride)},
                               {"ridge_period", every(r.ridge_period, stride)},
                               {"omega0", o.omega0}};
}
}  // namespace

json RunAnalysis::record(const std::string& summary_json) const {
  const Impl& m = *impl_;
  const json s = json::parse(summary_json);
  json meas = json::object();
  json arrays = json::object();
  // A note on the errors the summary's blocking analysis found too short to trust.
  const json quantities =
      s.contains("error_analysis") ? s["error_analysis"].value("quantities", json::object())
                                   : json::object();
  auto error_note = [&](const std::string& key) -> std::string {
    const auto it = quantities.find(key);
    if (it == quantities.end() || it->value("converged", true)) return "";
    const double neff = get_num(it->value("effective_samples", json()));
    return "error from fewer than " + std::to_string(obs::kPlateauBlocks) +
           " blocks of a correlation length" +
           (std::isfinite(neff) ? " (n_eff " + std::to_string(std::lround(neff)) + ")" : "") +
           ": the run is short for it, the error uncertain";
  };
  auto from_summary = [&](const std::string& name, const std::string& key) {
    meas[name] = measurement(get_num(s.value(key, json())), get_num(s.value(key + "_err", json())),
                             error_note(key));
  };
  from_summary("T_star", "T_star");
  from_summary("T_star_xx", "T_star_xx");
  from_summary("T_star_yy", "T_star_yy");
  from_summary("T_star_zz", "T_star_zz");
  const bool spins = std::holds_alternative<core::RoughWalton>(m.scene.tangential);
  if (spins) {
    from_summary("T_star_rot", "T_star_rot");
    from_summary("omega_y_star", "omega_y_star");
  } else {
    meas["T_star_rot"] = measurement(kNaN, kNaN, "smooth spheres carry no spin");
    meas["omega_y_star"] = measurement(kNaN, kNaN, "smooth spheres carry no spin");
  }
  {
    // Between walls: the wall-stress block of the summary (compare/run_driver.cpp).
    const json walls = s.value("walls", json());
    auto wall = [&](const std::string& name, const char* side, const std::string& key) {
      if (walls.is_null()) {
        meas[name] = measurement(kNaN, kNaN, "no walls in this scene");
        return;
      }
      const json& w = side ? walls.at(side) : walls;
      // The error analysis names the quantity by its summary path (walls.top.P_zz_star); the
      // friction, a ratio of two of them, has no entry of its own.
      meas[name] = measurement(get_num(w.value(key, json())), get_num(w.value(key + "_err", json())),
                               error_note("walls." + (side ? std::string(side) + "." : "") + key));
    };
    for (const char* side : {"bottom", "top"}) {
      wall(std::string("wall_P_star_zz_") + side, side, "P_zz_star");
      wall(std::string("wall_P_star_xz_") + side, side, "P_xz_star");
      wall(std::string("wall_friction_") + side, side, "friction");
    }
    wall("wall_power_in_star", nullptr, "power_in_star");
    wall("wall_dissipation_star", nullptr, "dissipation_star");
  }
  const json& p = s.at("P_star");
  const json& pe = s.at("P_star_err");
  meas["P_star_xz"] = measurement(get_num(p[0][2]), get_num(pe[0][2]), error_note("P_star_xz"));
  meas["P_star_zz"] = measurement(get_num(p[2][2]), get_num(pe[2][2]), error_note("P_star_zz"));
  {
    double tr = 0.0, e2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      tr += get_num(p[a][a]);
      e2 += std::pow(get_num(pe[a][a]), 2);
    }
    meas["pressure_star"] = measurement(tr / 3.0, std::sqrt(e2) / 3.0,
                                        "error assumes independent diagonal components");
  }

  // ---- free times ----
  const obs::FreeTimeResult ft = m.free_times->result();
  meas["mean_free_time_star"] =
      measurement(ft.mean_free_time.mean, ft.mean_free_time.error, "N dt / n_c, block-averaged");
  {
    json counts = json::array();
    for (auto c : ft.histogram.counts()) counts.push_back(c);
    arrays["free_time"] = {{"lo", m.free_time_options.tau_lo},
                           {"hi", m.free_time_options.tau_hi},
                           {"bins_per_decade", m.free_time_options.bins_per_decade},
                           {"edges", ft.histogram.edges()},
                           {"counts", counts},
                           {"underflow", ft.histogram.underflow()},
                           {"overflow", ft.histogram.overflow()},
                           {"mean_interval", num(ft.mean_interval.mean)},
                           {"mean_free_time", num(ft.mean_free_time.mean)},
                           {"pdf", pdf_json(ft.histogram.pdf())}};
  }

  // ---- MSD and D_z* ----
  {
    const obs::MsdCurve c = m.msd->curve();
    const obs::DiffusionFit f = m.msd->fit(obs::MsdComponent::kZ);
    if (f.found) {
      const double err = std::isfinite(f.block_error) ? f.block_error : f.fit_error;
      meas["D_star_z"] = measurement(
          f.diffusion, err,
          std::string(m.box.bounded ? "central tracers |Z*| < 0.1 at each origin; " : "") +
              "Einstein fit over t* in [" + std::to_string(f.t_start) + ", " +
              std::to_string(f.t_end) + "], " +
              (!std::isfinite(f.block_error) ? "OLS error"
               : f.block_error_converged
                   ? "blocking error over origins"
                   : "blocking error over origins, no plateau (run too short: error uncertain)"));
    } else {
      meas["D_star_z"] = measurement(kNaN, kNaN, "no diffusive window found in the MSD");
    }
    arrays["msd"] = {{"lag_time", c.lag_time},
                     {"origins", c.origins},
                     {"z", estimates(c.msd[2])},
                     {"y", estimates(c.msd[1])},
                     {"nonaffine_x", estimates(c.nonaffine_x)},
                     {"fit",
                      {{"found", f.found},
                       {"D", num(f.diffusion)},
                       {"intercept", num(f.intercept)},
                       {"t_start", num(f.t_start)},
                       {"t_end", num(f.t_end)}}}};
  }

  // ---- Q6 ----
  {
    const obs::BondOrderSummary b = m.bonds->summary();
    if (b.samples > 0 && !b.q.empty()) {
      meas["Q6"] = measurement(b.q[0].mean, b.q[0].error, "cutoff 1.2 sigma, whole box");
      meas["Q6_sqrtNb"] = measurement(b.q_sqrt_nb[0].mean, b.q_sqrt_nb[0].error,
                                      "mean N_b = " + std::to_string(b.bonds[0].mean));
    } else {
      meas["Q6"] = measurement(kNaN, kNaN, "no production samples");
      meas["Q6_sqrtNb"] = measurement(kNaN, kNaN, "no production samples");
    }
    for (std::size_t k = 0; k < 3; ++k) {
      const std::string name = std::string("_") + kThirds[k];
      if (m.box.bounded && b.samples > 0 && b.q.size() > k + 1) {
        const std::string note = std::string("bonds with midpoints in the ") + kThirds[k] +
                                 " third of the gap, mean N_b = " + std::to_string(b.bonds[k + 1].mean);
        meas["Q6" + name] = measurement(b.q[k + 1].mean, b.q[k + 1].error, note);
        meas["Q6_sqrtNb" + name] = measurement(b.q_sqrt_nb[k + 1].mean, b.q_sqrt_nb[k + 1].error, note);
      } else {
        const char* why = m.box.bounded ? "no production samples" : "no walls in this scene";
        meas["Q6" + name] = measurement(kNaN, kNaN, why);
        meas["Q6_sqrtNb" + name] = measurement(kNaN, kNaN, why);
      }
    }
    std::vector<double> t, q;
    for (const auto& smp : m.bonds->series()) {
      t.push_back(smp.t);
      q.push_back(smp.q_sqrt_nb.empty() ? kNaN : smp.q_sqrt_nb[0]);
    }
    arrays["q6"] = {{"t", thin(t, 400)}, {"q6_sqrt_nb", thin(q, 400)}, {"cutoff", m.settings.bond_cutoff}};
  }

  // ---- S(k_z) ----
  {
    const obs::StructureFactorResult sf = m.structure->result();
    std::size_t best = sf.k.size();
    for (std::size_t j = 0; j < sf.k.size(); ++j)
      if (sf.k[j] > kPeakKLo && sf.k[j] < kPeakKHi && (best == sf.k.size() || sf.s[j].mean > sf.s[best].mean))
        best = j;
    if (sf.samples > 0 && best < sf.k.size()) {
      meas["S_kz_peak"] = measurement(sf.s[best].mean, sf.s[best].error,
                                      "largest S(k_z) for 4 < k_z sigma < 10, at k_z sigma = " +
                                          std::to_string(sf.k[best]));
    } else {
      meas["S_kz_peak"] = measurement(kNaN, kNaN, "no production samples or no mode in range");
    }
    arrays["structure_factor"] = {{"k", sf.k}, {"S", estimates(sf.s)}, {"samples", sf.samples}};
    if (m.clusters) {
      const auto& c = m.clusters->clusters();
      arrays["clusters"] = {{"size_count", c.size_count()},
                            {"mean_kappa2", c.mean_kappa2()},
                            {"samples", c.samples()}};
      const obs::Estimate ms = obs::blocking_estimate(c.mean_size_series());
      const obs::Estimate k2 = obs::blocking_estimate(c.kappa2_series());
      meas["cluster_mean_size"] = measurement(
          ms.mean, ms.error, "mean size of the contact clusters of 2 or more particles, per sample");
      meas["cluster_kappa2"] = measurement(
          k2.mean, k2.error,
          "mean relative shape anisotropy of clusters of 3 or more (1: chain, 1/4: flat, 0: compact)");
    } else {
      meas["cluster_mean_size"] = measurement(kNaN, kNaN, "DEM runs only");
      meas["cluster_kappa2"] = measurement(kNaN, kNaN, "DEM runs only");
    }
    if (m.centres) arrays["centre_density"] = m.centres->result();
    if (m.wall_signal) {
      arrays["wall_signal"] = m.wall_signal->signal(kWallSignalPoints);
      arrays["wall_signal"]["production_start"] = m.t_eq;
      arrays["yz_projection"] = m.wall_signal->projection();
      arrays["yz_projection"]["ly"] = m.box.length[1];
      arrays["yz_projection"]["lz"] = m.box.length[core::kGradient];
      signal_analysis(*m.wall_signal, m.t_eq, arrays);
    }
  }

  // ---- mixing ----
  {
    const obs::MixingSeries& ms = m.mixing->series();
    const double lz = m.box.length[core::kGradient];
    std::vector<double> t, a1;
    for (std::size_t k = 0; k < ms.t.size(); ++k) {
      if (ms.t[k] < m.t_eq - 1e-9) continue;
      t.push_back(ms.t[k]);
      a1.push_back(ms.a1[k]);
    }
    const double noise = 1.0 / std::sqrt(2.0 * static_cast<double>(m.scene.particles.count));
    json fit_json = json::object();
    try {
      const obs::MixingDecayFit f = obs::fit_mixing_decay_auto(
          t, a1, lz, 1.0,
          m.box.bounded ? obs::MixingGeometry::kNoFluxWalls : obs::MixingGeometry::kPeriodic, noise);
      // Error of a single mixing event. The fluctuation of A1 (s.d. `noise`) relaxes with the
      // rate of the mode itself, so over a window of a few 1/lambda it is nearly one realisation:
      // the fit's error, which treats the points as independent, is far too small. Estimate
      // instead from the two ends of the window, taken as independent:
      //   d lambda = noise sqrt(A1(t_lo)^-2 + A1(t_hi)^-2) / (t_hi - t_lo),
      // with A1 from the fitted line; D* scales as lambda. The larger of the two is reported.
      const double a_lo = std::exp(f.fit.intercept + f.fit.slope * f.t_lo);
      const double a_hi = std::exp(f.fit.intercept + f.fit.slope * f.t_hi);
      const double d_rate =
          noise * std::sqrt(1.0 / (a_lo * a_lo) + 1.0 / (a_hi * a_hi)) / (f.t_hi - f.t_lo);
      const double d_err = std::max(f.diffusion_error, f.diffusion * d_rate / f.rate);
      meas["mixing_D_star"] = measurement(
          f.diffusion, d_err,
          "ln A1 slope over t* in [" + std::to_string(f.t_lo) + ", " + std::to_string(f.t_hi) +
              "] (production); error of one mixing event from the A1 noise at the window ends "
              "(fit error " + std::to_string(f.diffusion_error) + ")");
      fit_json = {{"rate", f.rate}, {"D", f.diffusion}, {"t_lo", f.t_lo}, {"t_hi", f.t_hi},
                  {"intercept", f.fit.intercept}};
    } catch (const std::exception& e) {
      meas["mixing_D_star"] = measurement(kNaN, kNaN, std::string("mixing fit failed: ") + e.what());
    }
    // Profiles at about 8 times, for the Fickian-series figure.
    json snaps = json::array();
    const std::size_t n = ms.t.size();
    for (std::size_t j = 0; j < 8 && n > 0; ++j) {
      const std::size_t k = std::min(n - 1, (j * (n - 1)) / 7);
      snaps.push_back({{"t", ms.t[k]}, {"fraction", ms.fraction[k]}});
    }
    arrays["mixing"] = {{"z", ms.z},
                        {"lz", lz},
                        {"t", thin(ms.t, 600)},
                        {"a1", thin(ms.a1, 600)},
                        {"t_eq", m.t_eq},
                        {"noise", noise},
                        {"fit", fit_json},
                        {"profiles", snaps}};
  }

  // ---- profiles ----
  {
    const obs::LayerProfile lp = m.profiles->result();
    arrays["profile"] = {{"z", lp.z},
                         {"lz", m.box.length[core::kGradient]},
                         {"samples", lp.samples},
                         {"solid_fraction", estimates(lp.solid_fraction)},
                         {"velocity_x", estimates(lp.velocity[0])},
                         {"T_x", estimates(lp.temperature[0])},
                         {"T_y", estimates(lp.temperature[1])},
                         {"T_z", estimates(lp.temperature[2])},
                         {"T", estimates(lp.temperature_mean)}};
    if (spins) {
      arrays["profile"]["spin_y"] = estimates(lp.spin[1]);
      arrays["profile"]["Theta"] = estimates(lp.rotational_temperature_mean);
    }
    // Between walls (Fig. 10): the grains are hottest next to the walls and slip there.
    const std::size_t nl = lp.z.size();
    if (m.box.bounded && nl >= 4 && lp.samples > 0) {
      const auto& T = lp.temperature_mean;
      const std::size_t c1 = (nl - 1) / 2, c2 = nl / 2;
      const double wall_t = 0.5 * (T[0].mean + T[nl - 1].mean);
      const double centre_t = 0.5 * (T[c1].mean + T[c2].mean);
      const double e_wall = 0.5 * std::hypot(T[0].error, T[nl - 1].error);
      const double e_centre = 0.5 * std::hypot(T[c1].error, T[c2].error);
      const double ratio = wall_t / centre_t;
      meas["wall_T_ratio"] =
          measurement(ratio, std::abs(ratio) * std::hypot(e_wall / wall_t, e_centre / centre_t),
                      "T* of the two wall layers over the two central layers (layer profile)");
      // Slip: how much faster the wall layer moves relative to its wall than the no-slip
      // wall-to-wall line would at the layer's centre, over the wall speed difference.
      const auto& walls = core::make_walls(m.scene);
      const auto& vx = lp.velocity[0];
      const double lz = m.box.length[core::kGradient];
      const double dv = walls[1].velocity_x - walls[0].velocity_x;
      const double line_b = dv / lz * (lp.z[0] + 0.5 * lz);
      const double line_t = dv / lz * (0.5 * lz - lp.z[nl - 1]);
      const double slip = 0.5 * ((vx[0].mean - walls[0].velocity_x - line_b) +
                                 (walls[1].velocity_x - vx[nl - 1].mean - line_t));
      // D_z* at the local shear rate (Fig. 11): the slope of V_x(z) over the central half of
      // the gap, in units of the apparent rate.
      std::vector<double> zc, vc, ec;
      for (std::size_t k = 0; k < nl; ++k)
        if (std::abs(lp.z[k]) < 0.25 * lz && vx[k].error > 0.0) {
          zc.push_back(lp.z[k]);
          vc.push_back(vx[k].mean);
          ec.push_back(vx[k].error);
        }
      const json dz = meas.value("D_star_z", json());
      if (zc.size() >= 3 && dz.is_object() && std::isfinite(get_num(dz.value("value", json())))) {
        const obs::LinearFit line = obs::fit_line_weighted(zc, vc, ec);
        const double rate = line.slope / m.box.shear_rate;
        const double d = get_num(dz["value"]), de = get_num(dz.value("error", json()));
        meas["local_shear_rate_star"] = measurement(
            rate, line.slope_error / m.box.shear_rate,
            "slope of V_x over |Z*| < 0.25 over the apparent rate (weighted by the layer means' "
            "block errors)");
        meas["D_star_z_local"] = measurement(
            d / rate, std::abs(d / rate) * std::hypot(de / d, line.slope_error / line.slope),
            "central-tracer D_z / (sigma^2 gamma_dot_local)");
      } else {
        meas["local_shear_rate_star"] = measurement(kNaN, kNaN, "too few central layers or no D_z");
        meas["D_star_z_local"] = measurement(kNaN, kNaN, "too few central layers or no D_z");
      }
      meas["wall_slip_star"] =
          measurement(slip / dv, 0.5 * std::hypot(vx[0].error, vx[nl - 1].error) / dv,
                      "wall layer's speed relative to its wall beyond the no-slip line, over the "
                      "wall speed difference, mean of both walls");
      // A loaded top wall's plane at its mean height (the summary's displacement top_z).
      double top_z = walls[1].plane_z;
      if (const json w = s.value("walls", json::object()); w.is_object() && w.contains("top") &&
          w["top"].is_object() && w["top"].value("top_z", json()).is_number())
        top_z += w["top"]["top_z"].get<double>();
      bed_and_flowing_layers(m.bonds->series(), lp, walls, top_z, meas);
    } else {
      for (const char* k : {"wall_T_ratio", "wall_slip_star", "local_shear_rate_star", "D_star_z_local",
                            "bed_thickness", "flowing_thickness", "Q6_sqrtNb_bed", "Q6_sqrtNb_flowing",
                            "flow_speed_max"})
        meas[k] = measurement(kNaN, kNaN, "no walls in this scene");
    }
  }

  // ---- light-particle profiles against the drift-diffusion equation (Eq. 25, Fig. 10) ----
  if (m.box.bounded) {
    json mix_theory = json::object();
    try {
      mix_theory = light_profiles_against_eq25(m.scene, m.box, m.profiles->result(),
                                               m.mixing->series(), meas);
    } catch (const std::exception& e) {
      meas["mixing_profile_rms"] = measurement(kNaN, kNaN, std::string("Eq. 25 comparison failed: ") + e.what());
    }
    if (!mix_theory.empty()) arrays["mixing_theory"] = mix_theory;
  } else {
    meas["mixing_profile_rms"] = measurement(kNaN, kNaN, "no walls in this scene");
  }

  // ---- velocity / spin PDFs ----
  {
    json pdf = json::object();
    static const char* kAxes[3] = {"x", "y", "z"};
    const double tz = get_num(meas["T_star_zz"]["value"]);
    for (int a = 0; a < 3; ++a) {
      const obs::Histogram& h = m.pdfs->velocity()[static_cast<std::size_t>(a)];
      json entry = pdf_json(h.pdf());
      try {
        const obs::StretchedForm sf = obs::stretched_form(h);
        entry["stretched"] = {{"ln_abs_v", sf.ln_abs_v}, {"y", sf.y}};
        const double sd = std::sqrt(get_num(meas[a == 0 ? "T_star_xx" : a == 1 ? "T_star_yy" : "T_star_zz"]["value"]));
        const obs::StretchedFit fit =
            obs::fit_stretched_exponent(sf, m.settings.pdf_fit_lo * sd, m.settings.pdf_fit_hi * sd);
        entry["slope"] = fit.exponent;
        entry["slope_error"] = fit.exponent_error;
        entry["intercept"] = fit.fit.intercept;
        if (a == 2)
          meas["pdf_slope_cz"] = measurement(
              fit.exponent, fit.exponent_error,
              "fit over |c_z| in [0.5, 3] sqrt(T_z*) (T_z* = " + std::to_string(tz) + ")");
      } catch (const std::exception& e) {
        if (a == 2) meas["pdf_slope_cz"] = measurement(kNaN, kNaN, e.what());
      }
      pdf[std::string("c_") + kAxes[a]] = entry;
    }
    if (spins) {
      for (int a = 0; a < 3; ++a) {
        const obs::Histogram& h = m.pdfs->spin()[static_cast<std::size_t>(a)];
        json entry = pdf_json(h.pdf());
        try {
          const obs::StretchedForm sf = obs::stretched_form(h);
          entry["stretched"] = {{"ln_abs_v", sf.ln_abs_v}, {"y", sf.y}};
        } catch (const std::exception&) {
        }
        pdf[std::string("omega_") + kAxes[a]] = entry;
      }
    }
    arrays["pdf"] = pdf;
  }

  json info = {{"n_particles", m.scene.particles.count},
               {"solid_fraction", m.scene.particles.solid_fraction},
               {"box", {m.box.length[0], m.box.length[1], m.box.length[2]}},
               {"sample_interval", m.dt_sample},
               {"equilibration", m.t_eq},
               {"production", m.t_prod},
               {"rough", spins},
               {"bounded", m.box.bounded},
               {"seed", m.scene.seed}};
  if (const auto* c = std::get_if<core::ConstantRestitution>(&m.scene.restitution)) {
    info["restitution"] = "constant";
    info["e0"] = c->e;
  } else {
    const auto& iv = std::get<core::ImpactVelocityRestitution>(m.scene.restitution);
    info["restitution"] = "impact_velocity";
    info["e0"] = iv.e0;
    info["V0_star"] = iv.v0 / (m.scene.particles.diameter * m.scene.shear_rate());
  }
  if (const auto* r = std::get_if<core::RoughWalton>(&m.scene.tangential)) {
    info["mu"] = r->mu;
    info["beta0"] = r->beta0;
  }
  info["engine"] = m.scene.engine == core::EngineKind::kDem ? "dem" : "edmd";
  if (const double g = m.scene.gravity().norm(); g > 0.0) {
    // Under gravity (Fig. 20): the paper's sigma gamma_dot^2 / g, and sigma for axes in cm.
    const double rate = m.scene.shear_rate();
    info["shear_over_gravity"] = m.scene.particles.diameter * rate * rate / g;
    info["diameter_m"] = m.scene.particles.diameter;
  }
  if (m.scene.engine == core::EngineKind::kDem) {
    // The DEM's laws are its own keys (the collision keys above describe hard spheres).
    const auto& d = m.scene.dem;
    info["tangential"] = d.tangential_model + (d.mu > 0.0 ? ", mu = " + core::format_value(d.mu) : "");
    if (d.normal_model == "hertz" && d.hertz_damping == "restitution") info["e0"] = d.restitution;
  }
  json summary_small = s;
  summary_small.erase("scene");
  return {{"measurements", meas}, {"arrays", arrays}, {"scene_info", info}, {"summary", summary_small}};
}

AlphaFit free_time_alpha(const json& record, double lo, double hi) {
  const json& ft = record.at("arrays").at("free_time");
  obs::LogHistogram h(ft.at("lo").get<double>(), ft.at("hi").get<double>(),
                      ft.at("bins_per_decade").get<std::size_t>());
  const auto edges = ft.at("edges").get<std::vector<double>>();
  const auto counts = ft.at("counts").get<std::vector<std::uint64_t>>();
  if (edges.size() != h.edges().size() || counts.size() + 1 != edges.size())
    throw std::runtime_error("free-time histogram in the run record does not match its settings");
  // Rebuild the histogram from its stored counts (one value at each bin's geometric centre).
  for (std::size_t k = 0; k < counts.size(); ++k) {
    const double c = std::sqrt(edges[k] * edges[k + 1]);
    for (std::uint64_t n = 0; n < counts[k]; ++n) h.add(c);
  }
  const double mft = get_num(ft.at("mean_free_time"));
  AlphaFit out;
  if (!std::isfinite(mft)) {
    out.alpha = out.error = kNaN;
    return out;
  }
  try {
    const obs::PowerLawFit f = obs::fit_power_law_max_likelihood(h, lo * mft, hi * mft);
    out.alpha = f.exponent;
    out.error = f.exponent_error;
    out.tau_lo = f.tau_lo;
    out.tau_hi = f.tau_hi;
    out.samples = f.samples;
  } catch (const std::exception&) {
    out.alpha = out.error = kNaN;
  }
  return out;
}

}  // namespace granular::compare::validation
