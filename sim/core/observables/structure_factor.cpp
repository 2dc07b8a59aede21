#include "sim/core/observables/structure_factor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/core/constants.hpp"

namespace granular::core::observables {

std::vector<std::complex<double>> density_modes_z(std::span<const Vec3> x, double lz,
                                                  std::size_t m_max) {
  if (!(lz > 0.0)) throw std::invalid_argument("density_modes_z: lz must be > 0");
  std::vector<std::complex<double>> q(m_max, {0.0, 0.0});
  if (x.empty()) return q;
  const double k1 = 2.0 * kPi / lz;
  for (const Vec3& p : x) {
    const std::complex<double> e1 = std::polar(1.0, k1 * p[kGradient]);
    std::complex<double> e = e1;
    for (std::size_t m = 0; m < m_max; ++m) {
      q[m] += e;
      e *= e1;
    }
  }
  const double norm = 1.0 / std::sqrt(static_cast<double>(x.size()));
  for (auto& v : q) v *= norm;
  return q;
}

std::vector<double> structure_factor_z(std::span<const Vec3> x, double lz, std::size_t m_max) {
  const auto q = density_modes_z(x, lz, m_max);
  std::vector<double> s(m_max);
  for (std::size_t m = 0; m < m_max; ++m) s[m] = std::norm(q[m]);
  return s;
}

StructureFactorObserver::StructureFactorObserver(StructureFactorOptions options)
    : options_(options),
      s_(std::max<std::size_t>(options.m_max, 1), options.block_count),
      f_(std::max<std::size_t>(options.m_max, 1) * (options.max_lag + 1), options.block_count) {
  if (options_.m_max == 0) throw std::invalid_argument("StructureFactorObserver: m_max = 0");
}

void StructureFactorObserver::on_sample(const Sample& s) {
  if (options_.production_only && !s.production) return;
  add(s.state);
}

void StructureFactorObserver::add(const ParticleState& state) {
  const double lz = state.box.length[kGradient];
  if (samples_ == 0) {
    lz_ = lz;
  } else if (lz != lz_) {
    throw std::runtime_error("StructureFactorObserver: box height changed");
  }
  const std::size_t mm = options_.m_max;
  const std::size_t lags = options_.max_lag;
  std::vector<std::complex<double>> q = density_modes_z(state.x, lz, mm);
  std::vector<double> s(mm);
  for (std::size_t m = 0; m < mm; ++m) s[m] = std::norm(q[m]);
  s_.add(s);
  if (lags > 0) {
    if (samples_ >= 1) {
      const double dt = state.time - t_prev_;
      if (samples_ == 1) {
        if (!(dt > 0.0)) throw std::runtime_error("StructureFactorObserver: time must increase");
        interval_ = dt;
      } else if (std::abs(dt - interval_) > options_.interval_tolerance * interval_) {
        throw std::runtime_error("StructureFactorObserver: samples are not equally spaced (" +
                                 std::to_string(dt) + " vs " + std::to_string(interval_) + ")");
      }
    }
    t_prev_ = state.time;
    // The new sample is lag 0 of a new origin and lag (age) of each pending origin.
    history_.push_back(q);
    pending_.emplace_back(mm * (lags + 1), 0.0);
    const std::size_t n_pending = pending_.size();
    for (std::size_t o = 0; o < n_pending; ++o) {
      const std::size_t lag = n_pending - 1 - o;
      const auto& q0 = history_[o];
      for (std::size_t m = 0; m < mm; ++m) {
        pending_[o][m * (lags + 1) + lag] = std::real(q0[m] * std::conj(q[m]));
      }
    }
    if (n_pending == lags + 1) {  // the oldest origin is complete
      f_.add(pending_.front());
      pending_.pop_front();
      history_.pop_front();
    }
  }
  ++samples_;
}

StructureFactorResult StructureFactorObserver::result() const {
  const std::size_t mm = options_.m_max;
  const std::size_t lags = options_.max_lag;
  StructureFactorResult r;
  r.lz = lz_;
  r.samples = samples_;
  r.k.resize(mm);
  for (std::size_t m = 0; m < mm; ++m) {
    r.k[m] = lz_ > 0.0 ? 2.0 * kPi * static_cast<double>(m + 1) / lz_ : 0.0;
  }
  r.s = s_.estimates();
  if (lags > 0) {
    r.sample_interval = interval_;
    // Include the incomplete origins with weight only on the lags they reached.
    BlockAverager all = f_;
    const std::size_t n_pending = pending_.size();
    for (std::size_t o = 0; o < n_pending; ++o) {
      const std::size_t reached = n_pending - 1 - o;
      std::vector<double> w(mm * (lags + 1), 0.0);
      for (std::size_t m = 0; m < mm; ++m) {
        for (std::size_t l = 0; l <= reached; ++l) w[m * (lags + 1) + l] = 1.0;
      }
      all.add(pending_[o], w);
    }
    r.lag_time.resize(lags + 1);
    for (std::size_t l = 0; l <= lags; ++l) r.lag_time[l] = static_cast<double>(l) * interval_;
    r.f.assign(mm, std::vector<Estimate>(lags + 1));
    for (std::size_t m = 0; m < mm; ++m) {
      for (std::size_t l = 0; l <= lags; ++l) r.f[m][l] = all.estimate(m * (lags + 1) + l);
    }
  }
  return r;
}

}  // namespace granular::core::observables
