#include "sim/core/observables/mixing.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/core/constants.hpp"

namespace granular::core::observables {

namespace {
double mode_wavenumber(MixingGeometry g) {
  return g == MixingGeometry::kPeriodic ? 2.0 * kPi : kPi;
}
}  // namespace

std::vector<double> species_fraction(const LayerGrid& grid, std::span<const Vec3> x,
                                     std::span<const std::uint8_t> species, std::uint8_t which) {
  grid.check();
  if (species.size() != x.size()) {
    throw std::invalid_argument("species_fraction: species and x differ in size");
  }
  std::vector<double> hit(grid.count, 0.0);
  std::vector<double> all(grid.count, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto l = grid.index(x[i][kGradient]);
    if (!l) continue;
    all[*l] += 1.0;
    if (species[i] == which) hit[*l] += 1.0;
  }
  std::vector<double> f(grid.count);
  for (std::size_t l = 0; l < grid.count; ++l) {
    f[l] = all[l] > 0.0 ? hit[l] / all[l] : std::numeric_limits<double>::quiet_NaN();
  }
  return f;
}

double slowest_mode_amplitude(std::span<const double> fraction, const LayerGrid& grid,
                              MixingGeometry geometry) {
  grid.check();
  if (fraction.size() != grid.count) {
    throw std::invalid_argument("slowest_mode_amplitude: profile size != layer count");
  }
  const double q = mode_wavenumber(geometry);
  const double w = 1.0 / static_cast<double>(grid.count);  // layer width in z*
  double a = 0.0;
  for (std::size_t l = 0; l < grid.count; ++l) {
    if (std::isnan(fraction[l])) continue;
    const double lo = -0.5 + static_cast<double>(l) * w;
    // integral of sin(q z*) over [lo, lo + w]
    const double s = (std::cos(q * lo) - std::cos(q * (lo + w))) / q;
    a += (fraction[l] - 0.5) * s;
  }
  return 2.0 * a;
}

MixingDecayFit fit_mixing_decay(std::span<const double> t, std::span<const double> a1, double lz,
                                double sigma, MixingGeometry geometry, double t_lo, double t_hi,
                                double noise) {
  if (t.size() != a1.size()) throw std::invalid_argument("fit_mixing_decay: size mismatch");
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> sy;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < t_lo || t[k] > t_hi || !(a1[k] > 0.0)) continue;
    x.push_back(t[k]);
    y.push_back(std::log(a1[k]));
    sy.push_back(noise / a1[k]);
  }
  if (x.size() < 3) throw std::invalid_argument("fit_mixing_decay: fewer than 3 points");
  MixingDecayFit f;
  f.fit = noise > 0.0 ? fit_line_weighted(x, y, sy) : fit_line(x, y);
  f.t_lo = x.front();
  f.t_hi = x.back();
  f.rate = -f.fit.slope;
  f.rate_error = f.fit.slope_error;
  const double q = mode_wavenumber(geometry);
  const double sigma_star = sigma / lz;
  const double factor = 1.0 / (q * q * sigma_star * sigma_star);
  f.diffusion = f.rate * factor;
  f.diffusion_error = f.rate_error * factor;
  return f;
}

MixingDecayFit fit_mixing_decay_auto(std::span<const double> t, std::span<const double> a1,
                                     double lz, double sigma, MixingGeometry geometry,
                                     double noise) {
  const double floor = 3.0 * noise;
  if (t.size() != a1.size() || t.empty()) {
    throw std::invalid_argument("fit_mixing_decay_auto: bad input");
  }
  std::size_t end = 0;
  while (end < a1.size() && a1[end] >= floor) ++end;
  if (end < 3) throw std::invalid_argument("fit_mixing_decay_auto: A1 is below the floor early");
  return fit_mixing_decay(t.first(end), a1.first(end), lz, sigma, geometry, t.front(), t[end - 1],
                          noise);
}

MixingObserver::MixingObserver(MixingOptions options) : options_(options) {
  options_.grid.check();
  if (options_.record_every == 0) throw std::invalid_argument("MixingObserver: record_every 0");
  series_.z.resize(options_.grid.count);
  for (std::size_t l = 0; l < options_.grid.count; ++l) series_.z[l] = options_.grid.centre(l);
}

void MixingObserver::on_sample(const Sample& s) {
  if (options_.production_only && !s.production) return;
  add(s.state);
}

void MixingObserver::add(const ParticleState& state) {
  if (seen_++ % options_.record_every != 0) return;
  std::vector<double> f = species_fraction(options_.grid, state.x, state.species, options_.species);
  series_.t.push_back(state.time);
  series_.a1.push_back(slowest_mode_amplitude(f, options_.grid, options_.geometry));
  series_.fraction.push_back(std::move(f));
}

}  // namespace granular::core::observables
