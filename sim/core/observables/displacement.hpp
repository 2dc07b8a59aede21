#pragma once
/// @file displacement.hpp
/// Mean-square displacements from unwrapped coordinates with many time origins, the non-affine
/// flow-direction displacement, the self-intermediate scattering function along z, diffusion
/// coefficients from an automatically chosen linear window (seed Eq. 19, THEORY.md 3.1), and
/// the dispersion of a tagged slab of tracers.
///
/// Units: those of the state (reduced: t* = gamma_dot t, lengths in sigma, so the fitted D is
/// D* = D / (sigma^2 gamma_dot)).
#include <array>
#include <cstdint>
#include <limits>
#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "sim/core/observables/block_averager.hpp"
#include "sim/core/observer.hpp"
#include "sim/core/state.hpp"
#include "sim/core/vec.hpp"

namespace granular::core::observables {

/// Local logarithmic slope d ln MSD / d ln t at each point, by the finite difference
/// ln(m[hi]/m[lo]) / ln(t[hi]/t[lo]) with lo = i - a, hi = i + a clipped to the data and
/// a = max(1, round(stencil * (i + 1))), i.e. a stencil that widens in proportion to the lag
/// (for equally spaced lags) to keep the slope noise bounded at long times. 2 = ballistic,
/// 1 = diffusive. NaN where undefined (non-positive values). t must be increasing and > 0.
[[nodiscard]] std::vector<double> local_log_slope(std::span<const double> t,
                                                  std::span<const double> msd,
                                                  double stencil = 0.2);

struct DiffusionFitOptions {
  double slope_tolerance = 0.1;      ///< |d ln MSD / d ln t - 1| <= this inside the window
  double min_origin_fraction = 0.5;  ///< drop the tail where origins < fraction * max(origins)
  std::size_t min_points = 5;        ///< fewer points in the window: found = false
  double stencil = 0.2;              ///< see local_log_slope()
};

/// Fit of MSD = 2 D t + c over the window [t_start, t_end].
struct DiffusionFit {
  bool found = false;      ///< a diffusive window of >= min_points points exists (else NaN D)
  double diffusion = 0.0;  ///< D = slope / 2
  double fit_error = 0.0;  ///< OLS standard error of D (assumes independent points: a lower bound)
  double block_error = 0.0;  ///< error of D from the blocking analysis of per-block fits; NaN if n/a
  bool block_error_converged = false;  ///< the blocking analysis reached a plateau
  double intercept = 0.0;    ///< c
  double t_start = 0.0;
  double t_end = 0.0;
  std::size_t first = 0;  ///< index range [first, last] of the window in the input arrays
  std::size_t last = 0;
  std::size_t points = 0;
  std::size_t usable = 0;           ///< points left after dropping the tail
  std::vector<double> local_slope;  ///< local_log_slope() of the usable points
};

/// Einstein fit <dr_a^2> = 2 D t + c (seed Eq. 19) with the window chosen automatically:
/// after dropping the tail where the number of origins is small, the window is the longest
/// contiguous run of points whose local slope is within slope_tolerance of 1. This skips the
/// ballistic regime (slope 2) and any sub-/super-diffusive stretch. Ties go to the later run.
/// `origins` may be empty (all points usable).
[[nodiscard]] DiffusionFit fit_diffusion(std::span<const double> t, std::span<const double> msd,
                                         std::span<const double> origins,
                                         const DiffusionFitOptions& options = {});

/// OLS fit of MSD = 2 D t + c over a given index window [first, last]; fills the fields above
/// except local_slope and block_error (NaN).
[[nodiscard]] DiffusionFit fit_diffusion_window(std::span<const double> t,
                                                std::span<const double> msd, std::size_t first,
                                                std::size_t last);

/// Components accumulated by MsdObserver.
enum class MsdComponent {
  kX,  ///< <(x_u(t) - x_u(0))^2>, unwrapped (includes the affine shear motion)
  kY,
  kZ,
  kNonAffineX,  ///< <dx_na^2>, dx_na = dx - gamma_dot int_0^t z_u dt' (THEORY.md 3.1)
  kTaylorX,     ///< <(dx - gamma_dot z_u(0) t)^2> = 2 D_xx t + ... + (2/3) gamma^2 D_zz t^3
};

struct MsdOptions {
  std::size_t max_lag = 200;              ///< longest lag, in samples
  std::size_t origin_stride = 10;         ///< a new time origin every this many samples
  std::size_t block_count = BlockAverager::kDefaultBlocks;           ///< minimum blocks of completed origins for errors
  std::optional<double> shear_rate;       ///< gamma_dot for the non-affine terms; default box value
  std::vector<double> self_scattering_k;  ///< k_z values for F_s(k_z, t) (may be empty)
  /// Tracers: at each time origin only the particles whose z (folded into the box) lies in
  /// [tag_z_lo, tag_z_hi) enter that origin's averages, e.g. the central slab of a bounded gap
  /// (seed Sec. IV A: -0.1 < Z* < 0.1). The default tags everything.
  double tag_z_lo = -std::numeric_limits<double>::infinity();
  double tag_z_hi = std::numeric_limits<double>::infinity();
  bool production_only = true;
  double interval_tolerance = 1e-6;  ///< relative tolerance on equal sample spacing
};

/// MSD curves at lags l h, l = 1..max_lag (h = the sampling interval measured from the data).
struct MsdCurve {
  double sample_interval = 0.0;
  std::size_t samples = 0;
  std::size_t blocks = 0;  ///< complete blocks of origins behind the error bars
  std::vector<double> lag_time;
  std::vector<double> origins;  ///< time origins contributing at each lag
  std::array<std::vector<Estimate>, 3> msd;
  std::vector<Estimate> nonaffine_x;
  std::vector<Estimate> taylor_x;
  std::vector<double> k;  ///< copy of self_scattering_k
  /// F_s(k, t) = (1/N) sum_j <cos(k (z_j(t) - z_j(0)))> per k (the sine part vanishes by
  /// symmetry); -> exp(-D k^2 t) for Fickian diffusion (THEORY.md 3.2).
  std::vector<std::vector<Estimate>> self_scattering;
};

/// On-line MSD with many time origins: a ring of stored configurations (unwrapped positions and
/// the running integral of z), one every origin_stride samples, each kept for max_lag samples.
/// Memory ~ (max_lag / origin_stride + 1) * N * 40 bytes. Samples must be equally spaced in
/// time (checked; std::runtime_error otherwise). Unwrapping uses ParticleState::unwrapped();
/// the z integral uses the trapezoid rule on the samples, which is exact when z_u is linear
/// between samples and otherwise has an error O(h^2) per interval.
class MsdObserver : public Observer {
 public:
  explicit MsdObserver(MsdOptions options);
  void on_sample(const Sample& s) override;
  void add(const ParticleState& state);
  /// Curves from completed origins plus the partial ones (which thin out the longest lags).
  [[nodiscard]] MsdCurve curve() const;
  /// Automatic-window Einstein fit of one component (with block errors from blocks of origins).
  [[nodiscard]] DiffusionFit fit(MsdComponent component,
                                 const DiffusionFitOptions& options = {}) const;

 private:
  struct Origin {
    std::size_t start = 0;     ///< sample index
    std::vector<Vec3> x0;      ///< unwrapped positions
    std::vector<double> iz0;   ///< running integral of z_u at the origin
    std::vector<double> sums;  ///< [lag-1][component], particle means
    std::vector<std::uint32_t> tagged;  ///< particles of this origin (all when not tagging)
    std::size_t filled = 0;    ///< lags done
  };
  [[nodiscard]] std::size_t components() const;
  void finish_origin(const Origin& o, BlockAverager& target) const;

  MsdOptions options_;
  BlockAverager averager_;  ///< one sample per completed origin: [lag-1][component]
  std::deque<Origin> active_;
  std::vector<Vec3> x_now_;
  std::vector<double> integral_z_;
  double t_prev_ = 0.0;
  double interval_ = 0.0;
  std::size_t index_ = 0;  ///< samples seen
  double shear_rate_ = 0.0;
};

/// Dispersion of the particles whose centres lie in the z-slab [z_lo, z_hi) at the tagging
/// sample (the first accepted one): variance and mean-square displacement of their unwrapped z.
struct TracerOptions {
  double z_lo = 0.0;
  double z_hi = 0.0;
  bool production_only = true;
};

struct TracerSeries {
  std::size_t tagged = 0;
  std::vector<double> t;
  std::vector<double> mean_z;
  std::vector<double> variance_z;  ///< (1/n) sum (z - mean z)^2 over the tagged set
  std::vector<double> msd_z;       ///< (1/n) sum (z - z(0))^2
};

class TracerDispersionObserver : public Observer {
 public:
  explicit TracerDispersionObserver(TracerOptions options);
  void on_sample(const Sample& s) override;
  void add(const ParticleState& state);
  [[nodiscard]] const TracerSeries& series() const { return series_; }

 private:
  TracerOptions options_;
  std::vector<std::size_t> tagged_;
  std::vector<double> z0_;
  TracerSeries series_;
};

/// D from the growth of the tagged set's variance, var(t) - var(0) = 2 D (t - t0) (no
/// initial correlation between position and displacement), with fit_diffusion's window rule
/// applied to the series after the tagging sample. D and the intercept refer to t - t0;
/// t_start / t_end are in the series' own times. With one tagging event the early points are
/// noisy (the cross term 2 cov(z0, dz) has relative size ~ 2 sqrt(var0 / (2 D t n))), which
/// fragments the automatic window; prefer the explicit-window overload for single runs.
[[nodiscard]] DiffusionFit fit_tracer_dispersion(const TracerSeries& series,
                                                 const DiffusionFitOptions& options = {});
/// Same, OLS over the samples with t_lo <= t <= t_hi (series times; the tagging sample itself
/// is excluded). Throws std::invalid_argument for fewer than 3 points.
[[nodiscard]] DiffusionFit fit_tracer_dispersion(const TracerSeries& series, double t_lo,
                                                 double t_hi);

}  // namespace granular::core::observables
