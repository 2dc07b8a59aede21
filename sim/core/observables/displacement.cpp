#include "sim/core/observables/displacement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/core/observables/least_squares.hpp"

namespace granular::core::observables {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kBase = 5;  // x, y, z, non-affine x, Taylor x

}  // namespace

std::vector<double> local_log_slope(std::span<const double> t, std::span<const double> msd,
                                    double stencil) {
  if (t.size() != msd.size()) throw std::invalid_argument("local_log_slope: size mismatch");
  const std::size_t n = t.size();
  std::vector<double> s(n, kNaN);
  if (n < 2) return s;
  for (std::size_t i = 0; i < n; ++i) {
    const auto a = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::lround(stencil * static_cast<double>(i + 1))));
    const std::size_t lo = i >= a ? i - a : 0;
    const std::size_t hi = std::min(n - 1, i + a);
    if (!(msd[lo] > 0.0) || !(msd[hi] > 0.0) || !(t[lo] > 0.0) || !(t[hi] > t[lo])) continue;
    s[i] = std::log(msd[hi] / msd[lo]) / std::log(t[hi] / t[lo]);
  }
  return s;
}

DiffusionFit fit_diffusion_window(std::span<const double> t, std::span<const double> msd,
                                  std::size_t first, std::size_t last) {
  if (t.size() != msd.size() || last >= t.size() || first > last) {
    throw std::invalid_argument("fit_diffusion_window: bad window");
  }
  DiffusionFit f;
  f.first = first;
  f.last = last;
  f.points = last - first + 1;
  f.t_start = t[first];
  f.t_end = t[last];
  f.block_error = kNaN;
  if (f.points < 3) throw std::invalid_argument("fit_diffusion_window: need >= 3 points");
  const LinearFit lf = fit_line(t.subspan(first, f.points), msd.subspan(first, f.points));
  f.found = true;
  f.diffusion = 0.5 * lf.slope;
  f.fit_error = 0.5 * lf.slope_error;
  f.intercept = lf.intercept;
  return f;
}

DiffusionFit fit_diffusion(std::span<const double> t, std::span<const double> msd,
                           std::span<const double> origins, const DiffusionFitOptions& options) {
  if (t.size() != msd.size() || (!origins.empty() && origins.size() != t.size())) {
    throw std::invalid_argument("fit_diffusion: size mismatch");
  }
  // Usable prefix: enough origins, positive finite MSD.
  double max_origins = 0.0;
  for (double o : origins) max_origins = std::max(max_origins, o);
  std::size_t usable = 0;
  while (usable < t.size()) {
    const bool ok_origin =
        origins.empty() ||
        (origins[usable] > 0.0 && origins[usable] >= options.min_origin_fraction * max_origins);
    if (!ok_origin || !(msd[usable] > 0.0) || !std::isfinite(msd[usable])) break;
    ++usable;
  }
  DiffusionFit f;
  f.diffusion = kNaN;
  f.fit_error = kNaN;
  f.intercept = kNaN;
  f.block_error = kNaN;
  f.usable = usable;
  f.local_slope = local_log_slope(t.first(usable), msd.first(usable), options.stencil);
  // Longest run with |slope - 1| <= tolerance (later run wins ties).
  std::size_t best_first = 0;
  std::size_t best_len = 0;
  std::size_t run_first = 0;
  std::size_t run_len = 0;
  for (std::size_t i = 0; i < usable; ++i) {
    const double s = f.local_slope[i];
    if (std::isfinite(s) && std::abs(s - 1.0) <= options.slope_tolerance) {
      if (run_len == 0) run_first = i;
      ++run_len;
      if (run_len >= best_len) {
        best_len = run_len;
        best_first = run_first;
      }
    } else {
      run_len = 0;
    }
  }
  if (best_len < std::max<std::size_t>(options.min_points, 3)) return f;
  DiffusionFit w = fit_diffusion_window(t, msd, best_first, best_first + best_len - 1);
  w.usable = usable;
  w.local_slope = std::move(f.local_slope);
  return w;
}

// ---- MsdObserver ------------------------------------------------------------------------

MsdObserver::MsdObserver(MsdOptions options)
    : options_(std::move(options)),
      averager_(options_.max_lag * (kBase + options_.self_scattering_k.size()),
                options_.block_count) {
  if (options_.max_lag == 0 || options_.origin_stride == 0) {
    throw std::invalid_argument("MsdObserver: max_lag and origin_stride must be >= 1");
  }
}

std::size_t MsdObserver::components() const { return kBase + options_.self_scattering_k.size(); }

void MsdObserver::on_sample(const Sample& s) {
  if (options_.production_only && !s.production) return;
  add(s.state);
}

void MsdObserver::add(const ParticleState& state) {
  const std::size_t n = state.size();
  if (n == 0) throw std::invalid_argument("MsdObserver: empty state");
  if (index_ > 0 && n != x_now_.size()) {
    throw std::invalid_argument("MsdObserver: particle number changed");
  }
  const double t = state.time;
  std::vector<Vec3> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = state.unwrapped(i);
  if (index_ == 0) {
    shear_rate_ = options_.shear_rate.value_or(state.box.shear_rate);
    integral_z_.assign(n, 0.0);
  } else {
    const double dt = t - t_prev_;
    if (index_ == 1) {
      if (!(dt > 0.0)) throw std::runtime_error("MsdObserver: sample times must increase");
      interval_ = dt;
    } else if (std::abs(dt - interval_) > options_.interval_tolerance * interval_) {
      throw std::runtime_error("MsdObserver: samples are not equally spaced (interval " +
                               std::to_string(dt) + " vs " + std::to_string(interval_) + ")");
    }
    for (std::size_t i = 0; i < n; ++i) {
      integral_z_[i] += 0.5 * dt * (x_now_[i][kGradient] + x[i][kGradient]);
    }
  }
  x_now_ = std::move(x);
  t_prev_ = t;

  const std::size_t q = components();
  for (Origin& o : active_) {
    const std::size_t lag = index_ - o.start;  // >= 1
    const double tau = static_cast<double>(lag) * interval_;
    double* out = &o.sums[(lag - 1) * q];
    std::fill(out, out + q, 0.0);
    const double inv_n = 1.0 / static_cast<double>(o.tagged.size());
    for (const std::uint32_t i : o.tagged) {
      const Vec3 d = x_now_[i] - o.x0[i];
      out[0] += d[0] * d[0];
      out[1] += d[1] * d[1];
      out[2] += d[2] * d[2];
      const double na = d[0] - shear_rate_ * (integral_z_[i] - o.iz0[i]);
      out[3] += na * na;
      const double ty = d[0] - shear_rate_ * o.x0[i][kGradient] * tau;
      out[4] += ty * ty;
      for (std::size_t k = 0; k < options_.self_scattering_k.size(); ++k) {
        out[kBase + k] += std::cos(options_.self_scattering_k[k] * d[kGradient]);
      }
    }
    for (std::size_t c = 0; c < q; ++c) out[c] *= inv_n;
    o.filled = lag;
  }
  while (!active_.empty() && active_.front().filled == options_.max_lag) {
    finish_origin(active_.front(), averager_);
    active_.pop_front();
  }
  if (index_ % options_.origin_stride == 0) {
    Origin o;
    o.start = index_;
    o.x0 = x_now_;
    o.iz0 = integral_z_;
    o.sums.assign(options_.max_lag * q, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const double z = state.x[i][kGradient];
      if (z >= options_.tag_z_lo && z < options_.tag_z_hi) o.tagged.push_back(static_cast<std::uint32_t>(i));
    }
    if (!o.tagged.empty()) active_.push_back(std::move(o));
  }
  ++index_;
}

void MsdObserver::finish_origin(const Origin& o, BlockAverager& target) const {
  const std::size_t q = components();
  std::vector<double> w(o.sums.size(), 0.0);
  std::fill(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(o.filled * q), 1.0);
  target.add(o.sums, w);
}

MsdCurve MsdObserver::curve() const {
  BlockAverager all = averager_;
  for (const Origin& o : active_) {
    if (o.filled > 0) finish_origin(o, all);
  }
  const std::size_t q = components();
  const std::size_t lags = options_.max_lag;
  MsdCurve c;
  c.sample_interval = interval_;
  c.samples = index_;
  c.blocks = averager_.complete_blocks();
  c.k = options_.self_scattering_k;
  c.lag_time.resize(lags);
  c.origins.resize(lags);
  for (auto& v : c.msd) v.resize(lags);
  c.nonaffine_x.resize(lags);
  c.taylor_x.resize(lags);
  c.self_scattering.assign(c.k.size(), std::vector<Estimate>(lags));
  for (std::size_t l = 0; l < lags; ++l) {
    c.lag_time[l] = static_cast<double>(l + 1) * interval_;
    c.origins[l] = all.total_weight(l * q);
    for (std::size_t a = 0; a < 3; ++a) c.msd[a][l] = all.estimate(l * q + a);
    c.nonaffine_x[l] = all.estimate(l * q + 3);
    c.taylor_x[l] = all.estimate(l * q + 4);
    for (std::size_t k = 0; k < c.k.size(); ++k) {
      c.self_scattering[k][l] = all.estimate(l * q + kBase + k);
    }
  }
  return c;
}

DiffusionFit MsdObserver::fit(MsdComponent component, const DiffusionFitOptions& options) const {
  const MsdCurve c = curve();
  const auto comp = static_cast<std::size_t>(component);
  const std::vector<Estimate>& est = comp < 3                                 ? c.msd[comp]
                                     : component == MsdComponent::kNonAffineX ? c.nonaffine_x
                                                                              : c.taylor_x;
  std::vector<double> m(est.size());
  for (std::size_t l = 0; l < est.size(); ++l) m[l] = est[l].mean;
  DiffusionFit f = fit_diffusion(c.lag_time, m, c.origins, options);
  if (!f.found) return f;
  // Block error: the same window fitted in every complete block of origins.
  const std::size_t q = components();
  const std::size_t blocks = averager_.complete_blocks();
  if (blocks >= 2) {
    std::vector<std::vector<double>> per_lag(f.points);
    for (std::size_t p = 0; p < f.points; ++p) {
      per_lag[p] = averager_.block_values((f.first + p) * q + comp);
    }
    std::vector<double> d(blocks);
    std::vector<double> y(f.points);
    const std::span<const double> tw(c.lag_time.data() + f.first, f.points);
    for (std::size_t b = 0; b < blocks; ++b) {
      for (std::size_t p = 0; p < f.points; ++p) y[p] = per_lag[p][b];
      d[b] = 0.5 * fit_line(tw, y).slope;
    }
    // Consecutive blocks of origins overlap in time when the lags are long: the blocking
    // analysis of the per-block slopes finds how many blocks make one independent sample.
    const Blocking an = blocking(d);
    f.block_error = an.error;
    f.block_error_converged = an.converged;
  }
  return f;
}

// ---- tracer dispersion -----------------------------------------------------------------

TracerDispersionObserver::TracerDispersionObserver(TracerOptions options) : options_(options) {
  if (!(options_.z_hi > options_.z_lo)) {
    throw std::invalid_argument("TracerDispersionObserver: need z_hi > z_lo");
  }
}

void TracerDispersionObserver::on_sample(const Sample& s) {
  if (options_.production_only && !s.production) return;
  add(s.state);
}

void TracerDispersionObserver::add(const ParticleState& state) {
  if (series_.t.empty()) {
    for (std::size_t i = 0; i < state.size(); ++i) {
      const double z = state.x[i][kGradient];
      if (z >= options_.z_lo && z < options_.z_hi) {
        tagged_.push_back(i);
        z0_.push_back(state.unwrapped(i)[kGradient]);
      }
    }
    series_.tagged = tagged_.size();
    if (tagged_.empty()) throw std::runtime_error("TracerDispersionObserver: empty slab");
  }
  double s1 = 0.0;
  double s2 = 0.0;
  double sd = 0.0;
  for (std::size_t k = 0; k < tagged_.size(); ++k) {
    const double z = state.unwrapped(tagged_[k])[kGradient];
    s1 += z;
    sd += (z - z0_[k]) * (z - z0_[k]);
  }
  const auto n = static_cast<double>(tagged_.size());
  const double mean = s1 / n;
  for (std::size_t k = 0; k < tagged_.size(); ++k) {
    const double d = state.unwrapped(tagged_[k])[kGradient] - mean;
    s2 += d * d;
  }
  series_.t.push_back(state.time);
  series_.mean_z.push_back(mean);
  series_.variance_z.push_back(s2 / n);
  series_.msd_z.push_back(sd / n);
}

DiffusionFit fit_tracer_dispersion(const TracerSeries& series, const DiffusionFitOptions& options) {
  if (series.t.size() < 2) throw std::invalid_argument("fit_tracer_dispersion: too few samples");
  std::vector<double> t(series.t.size() - 1);
  std::vector<double> g(t.size());
  for (std::size_t k = 1; k < series.t.size(); ++k) {
    t[k - 1] = series.t[k] - series.t[0];
    g[k - 1] = series.variance_z[k] - series.variance_z[0];
  }
  DiffusionFit f = fit_diffusion(t, g, {}, options);
  // Report the window in the series' own time axis.
  if (f.found) {
    f.t_start += series.t[0];
    f.t_end += series.t[0];
  }
  return f;
}

DiffusionFit fit_tracer_dispersion(const TracerSeries& series, double t_lo, double t_hi) {
  std::vector<double> t;
  std::vector<double> g;
  for (std::size_t k = 1; k < series.t.size(); ++k) {
    if (series.t[k] < t_lo || series.t[k] > t_hi) continue;
    t.push_back(series.t[k] - series.t[0]);
    g.push_back(series.variance_z[k] - series.variance_z[0]);
  }
  if (t.size() < 3) throw std::invalid_argument("fit_tracer_dispersion: < 3 points in window");
  DiffusionFit f = fit_diffusion_window(t, g, 0, t.size() - 1);
  f.usable = t.size();
  f.t_start += series.t[0];
  f.t_end += series.t[0];
  return f;
}

}  // namespace granular::core::observables
