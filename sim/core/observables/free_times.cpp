#include "sim/core/observables/free_times.hpp"

#include <algorithm>
#include <boost/math/tools/minima.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/core/observables/least_squares.hpp"

namespace granular::core::observables {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct UsedBins {
  std::size_t first = 0;
  std::size_t last = 0;  ///< exclusive
};

UsedBins used_bins(const LogHistogram& h, double tau_lo, double tau_hi) {
  const auto& e = h.edges();
  // Relative slack of 1e-12 so that a range given exactly on an edge includes that bin.
  UsedBins u;
  u.first = e.size();
  for (std::size_t k = 0; k + 1 < e.size(); ++k) {
    if (e[k] >= tau_lo * (1.0 - 1e-12) && e[k + 1] <= tau_hi * (1.0 + 1e-12)) {
      if (u.first == e.size()) u.first = k;
      u.last = k + 1;
    }
  }
  if (u.first == e.size()) u.first = u.last = 0;
  return u;
}

}  // namespace

LogHistogram::LogHistogram(double lo, double hi, std::size_t bins_per_decade)
    : lo_(lo), per_decade_(bins_per_decade) {
  if (!(lo > 0.0) || !(hi > lo) || bins_per_decade == 0) {
    throw std::invalid_argument("LogHistogram: need 0 < lo < hi and bins_per_decade >= 1");
  }
  const auto bins = static_cast<std::size_t>(
      std::ceil(static_cast<double>(per_decade_) * std::log10(hi / lo) - 1e-9));
  edges_.resize(bins + 1);
  for (std::size_t k = 0; k <= bins; ++k) {
    edges_[k] = lo * std::pow(10.0, static_cast<double>(k) / static_cast<double>(per_decade_));
  }
  counts_.assign(bins, 0);
}

void LogHistogram::add(double value) {
  ++total_;
  if (!(value >= lo_)) {
    ++under_;
    return;
  }
  if (value >= edges_.back()) {
    ++over_;
    return;
  }
  const double u = static_cast<double>(per_decade_) * std::log10(value / lo_);
  auto k = std::min(static_cast<std::size_t>(u), counts_.size() - 1);
  // Guard rounding at the edges: the edges array is the definition.
  if (k > 0 && value < edges_[k]) --k;
  if (k + 1 < counts_.size() && value >= edges_[k + 1]) ++k;
  ++counts_[k];
}

Pdf LogHistogram::pdf() const {
  Pdf p;
  const std::size_t n = counts_.size();
  p.edges = edges_;
  p.counts = counts_;
  p.total = total_;
  p.centres.resize(n);
  p.density.resize(n);
  p.error.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double w = edges_[k + 1] - edges_[k];
    const double norm = total_ > 0 ? 1.0 / (static_cast<double>(total_) * w) : 0.0;
    p.centres[k] = std::sqrt(edges_[k] * edges_[k + 1]);
    p.density[k] = static_cast<double>(counts_[k]) * norm;
    p.error[k] = std::sqrt(static_cast<double>(counts_[k])) * norm;
  }
  return p;
}

PowerLawFit fit_power_law_least_squares(const LogHistogram& h, double tau_lo, double tau_hi) {
  const UsedBins u = used_bins(h, tau_lo, tau_hi);
  const Pdf p = h.pdf();
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> s;
  PowerLawFit f;
  for (std::size_t k = u.first; k < u.last; ++k) {
    if (p.counts[k] == 0) continue;
    x.push_back(std::log(p.centres[k]));
    y.push_back(std::log(p.density[k]));
    s.push_back(1.0 / std::sqrt(static_cast<double>(p.counts[k])));
    f.samples += p.counts[k];
  }
  if (x.size() < 3) throw std::invalid_argument("fit_power_law_least_squares: < 3 bins");
  const LinearFit lf = fit_line_weighted(x, y, s);
  f.exponent = -lf.slope;
  f.exponent_error = lf.slope_error;
  f.tau_lo = p.edges[u.first];
  f.tau_hi = p.edges[u.last];
  f.bins = u.last - u.first;
  return f;
}

PowerLawFit fit_power_law_max_likelihood(const LogHistogram& h, double tau_lo, double tau_hi) {
  const UsedBins u = used_bins(h, tau_lo, tau_hi);
  if (u.last - u.first < 2) throw std::invalid_argument("fit_power_law_max_likelihood: < 2 bins");
  const auto& e = h.edges();
  const auto& c = h.counts();
  std::uint64_t n_total = 0;
  for (std::size_t k = u.first; k < u.last; ++k) n_total += c[k];
  if (n_total == 0) throw std::invalid_argument("fit_power_law_max_likelihood: no counts");
  const double l_lo = std::log(e[u.first]);
  const double d_tot = std::log(e[u.last]) - l_lo;
  // ln P_k = v (l_k - l_lo) + ln[expm1(v d_k) / expm1(v d_tot)], v = 1 - alpha; the v -> 0
  // limit is ln(d_k / d_tot). Numerically stable for all v.
  auto neg_log_likelihood = [&](double alpha) {
    const double v = 1.0 - alpha;
    double ll = 0.0;
    for (std::size_t k = u.first; k < u.last; ++k) {
      if (c[k] == 0) continue;
      const double lk = std::log(e[k]);
      const double dk = std::log(e[k + 1]) - lk;
      double lp = 0.0;
      if (std::abs(v) < 1e-12) {
        lp = std::log(dk / d_tot);
      } else {
        lp = v * (lk - l_lo) + std::log(std::expm1(v * dk) / std::expm1(v * d_tot));
      }
      ll += static_cast<double>(c[k]) * lp;
    }
    return -ll;
  };
  const auto best = boost::math::tools::brent_find_minima(neg_log_likelihood, -10.0, 20.0, 50);
  PowerLawFit f;
  f.exponent = best.first;
  const double step = 1e-3 * std::max(1.0, std::abs(best.first));
  const double curv = (neg_log_likelihood(best.first + step) - 2.0 * best.second +
                       neg_log_likelihood(best.first - step)) /
                      (step * step);
  f.exponent_error = curv > 0.0 ? 1.0 / std::sqrt(curv) : kNaN;
  f.tau_lo = e[u.first];
  f.tau_hi = e[u.last];
  f.bins = u.last - u.first;
  f.samples = n_total;
  return f;
}

FreeTimeObserver::FreeTimeObserver(FreeTimeOptions options)
    : options_(options),
      histogram_(options.tau_lo, options.tau_hi, options.bins_per_decade),
      rate_(1, options.block_count) {
  if (!options_.production_only) active_ = true;
}

void FreeTimeObserver::activate() {
  active_ = true;
  last_.assign(last_.size(), kNaN);
  participations_ = 0;
  have_sample_ = false;
}

void FreeTimeObserver::on_sample(const Sample& s) {
  if (!active_) {
    if (!s.production) return;
    activate();
  }
  const double t = s.state.time;
  if (have_sample_ && t > t_sample_) {
    rate_.add_sums(static_cast<double>(s.state.size()) * (t - t_sample_),
                   static_cast<double>(participations_));
  }
  participations_ = 0;
  t_sample_ = t;
  have_sample_ = true;
}

void FreeTimeObserver::record(std::int64_t particle, double t) {
  if (particle < 0) return;
  const auto i = static_cast<std::size_t>(particle);
  if (i >= last_.size()) last_.resize(i + 1, kNaN);
  const double prev = last_[i];
  last_[i] = t;
  ++participations_;
  if (std::isnan(prev)) return;
  const double tau = t - prev;
  histogram_.add(tau);
  sum_tau_ += tau;
  sum_tau2_ += tau * tau;
  ++intervals_;
}

void FreeTimeObserver::on_collision(const CollisionRecord& c) {
  if (!active_) return;
  ++collisions_;
  record(c.i, c.t);
  record(c.j, c.t);  // j = -1 (wall) is ignored
}

FreeTimeResult FreeTimeObserver::result() const {
  Estimate interval{kNaN, kNaN};
  if (intervals_ > 0) {
    const auto n = static_cast<double>(intervals_);
    interval.mean = sum_tau_ / n;
    if (intervals_ > 1) {
      const double var = std::max(0.0, (sum_tau2_ - n * interval.mean * interval.mean) / (n - 1.0));
      interval.error = std::sqrt(var / n);
    }
  }
  return FreeTimeResult{histogram_, interval, rate_.estimate(0), intervals_, collisions_};
}

}  // namespace granular::core::observables
