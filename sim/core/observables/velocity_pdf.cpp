#include "sim/core/observables/velocity_pdf.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/core/observables/layer_profiles.hpp"

namespace granular::core::observables {

Histogram::Histogram(double lo, double hi, std::size_t bins) : lo_(lo), hi_(hi) {
  if (!(hi > lo) || bins == 0) throw std::invalid_argument("Histogram: need hi > lo, bins >= 1");
  inv_width_ = static_cast<double>(bins) / (hi - lo);
  counts_.assign(bins, 0);
}

void Histogram::add(double value) {
  ++total_;
  if (!(value >= lo_)) {  // NaN counts as underflow
    ++under_;
    return;
  }
  if (value >= hi_) {
    ++over_;
    return;
  }
  const auto k = std::min(static_cast<std::size_t>((value - lo_) * inv_width_),
                          counts_.size() - 1);  // rounding just below hi
  ++counts_[k];
}

void Histogram::add(const Histogram& other) {
  if (other.lo_ != lo_ || other.hi_ != hi_ || other.counts_.size() != counts_.size()) {
    throw std::invalid_argument("Histogram::add: different binning");
  }
  for (std::size_t k = 0; k < counts_.size(); ++k) counts_[k] += other.counts_[k];
  total_ += other.total_;
  under_ += other.under_;
  over_ += other.over_;
}

Pdf Histogram::pdf() const {
  Pdf p;
  const std::size_t n = counts_.size();
  const double w = (hi_ - lo_) / static_cast<double>(n);
  p.total = total_;
  p.counts = counts_;
  p.edges.resize(n + 1);
  for (std::size_t k = 0; k <= n; ++k) p.edges[k] = lo_ + static_cast<double>(k) * w;
  p.centres.resize(n);
  p.density.resize(n);
  p.error.resize(n);
  const double norm = total_ > 0 ? 1.0 / (static_cast<double>(total_) * w) : 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    p.centres[k] = lo_ + (static_cast<double>(k) + 0.5) * w;
    p.density[k] = static_cast<double>(counts_[k]) * norm;
    p.error[k] = std::sqrt(static_cast<double>(counts_[k])) * norm;
  }
  return p;
}

StretchedForm stretched_form(const Histogram& histogram) {
  const std::size_t n = histogram.bins();
  const double scale = std::max(std::abs(histogram.lo()), std::abs(histogram.hi()));
  if (n % 2 == 0 || std::abs(histogram.lo() + histogram.hi()) > 1e-12 * scale) {
    throw std::invalid_argument(
        "stretched_form: histogram must be symmetric about 0 with an odd number of bins");
  }
  const Pdf p = histogram.pdf();
  const std::size_t mid = n / 2;
  StretchedForm f;
  f.p0 = p.density[mid];
  f.p0_error = p.error[mid];
  if (!(f.p0 > 0.0)) return f;
  for (std::size_t k = 1; k <= mid; ++k) {
    const double pk = 0.5 * (p.density[mid + k] + p.density[mid - k]);
    // Poisson error of the folded bin: sqrt(n+ + n-) / (2 N w) = 0.5 sqrt(e+^2 + e-^2).
    const double ek = 0.5 * std::hypot(p.error[mid + k], p.error[mid - k]);
    const double ph = pk / f.p0;
    if (!(ph > 0.0) || !(ph < 1.0)) continue;
    const double l = std::log(ph);
    f.abs_v.push_back(p.centres[mid + k]);
    f.ln_abs_v.push_back(std::log(p.centres[mid + k]));
    f.p.push_back(pk);
    f.p_error.push_back(ek);
    f.y.push_back(std::log(-l));
    f.y_error.push_back(ek / (pk * std::abs(l)));
  }
  return f;
}

StretchedFit fit_stretched_exponent(const StretchedForm& form, double v_lo, double v_hi) {
  // Points valid for p0 and for p0 -+ its error, so that the three fits share them.
  const std::array<double, 3> p0s = {form.p0, form.p0 - form.p0_error, form.p0 + form.p0_error};
  std::vector<std::size_t> use;
  for (std::size_t i = 0; i < form.abs_v.size(); ++i) {
    if (form.abs_v[i] < v_lo || form.abs_v[i] > v_hi) continue;
    bool ok = true;
    for (double p0 : p0s) ok = ok && p0 > 0.0 && form.p[i] / p0 < 1.0;
    if (ok) use.push_back(i);
  }
  if (use.size() < 3) {
    throw std::invalid_argument("fit_stretched_exponent: fewer than 3 usable points in range");
  }
  std::array<LinearFit, 3> fits{};
  for (std::size_t f = 0; f < 3; ++f) {
    std::vector<double> x;
    std::vector<double> y;
    std::vector<double> s;
    for (std::size_t i : use) {
      const double l = std::log(form.p[i] / p0s[f]);
      x.push_back(form.ln_abs_v[i]);
      y.push_back(std::log(-l));
      s.push_back(form.p_error[i] / (form.p[i] * std::abs(l)));
    }
    fits[f] = fit_line_weighted(x, y, s);
  }
  StretchedFit r;
  r.fit = fits[0];
  r.exponent = fits[0].slope;
  r.fit_error = fits[0].slope_error;
  r.p0_error = 0.5 * std::abs(fits[2].slope - fits[1].slope);
  r.exponent_error = std::hypot(r.fit_error, r.p0_error);
  r.v_lo = form.abs_v[use.front()];
  r.v_hi = form.abs_v[use.back()];
  return r;
}

namespace {
std::array<Histogram, 3> make_three(double range, std::size_t bins) {
  return {Histogram(-range, range, bins), Histogram(-range, range, bins),
          Histogram(-range, range, bins)};
}
}  // namespace

VelocityPdfObserver::VelocityPdfObserver(VelocityPdfOptions options)
    : options_(options),
      velocity_(make_three(options.velocity_range, options.bins)),
      spin_(make_three(options.spin_range, options.bins)) {
  options_.grid.check();
  if (options_.bins % 2 == 0) {
    throw std::invalid_argument("VelocityPdfObserver: bins must be odd (a bin centred on 0)");
  }
}

void VelocityPdfObserver::on_sample(const Sample& s) {
  if (options_.production_only && !s.production) return;
  add(s.state);
}

void VelocityPdfObserver::add(const ParticleState& state) {
  const double area = state.box.length[kFlow] * state.box.length[kVorticity];
  const LayerSnapshot snap = layer_snapshot(options_.grid, state.x, state.v, state.omega, area, 1.0,
                                            options_.affine_shear_rate);
  const bool spins = !state.omega.empty();
  for (std::size_t i = 0; i < state.size(); ++i) {
    const double z = state.x[i][kGradient];
    if (options_.restrict_to_slab && !(z >= options_.slab_lo && z < options_.slab_hi)) continue;
    const auto l = options_.grid.index(z);
    if (!l) continue;
    Vec3 c = state.v[i];
    c[kFlow] -= options_.affine_shear_rate * z;
    c -= snap.mean_relative[*l];
    for (int a = 0; a < 3; ++a) velocity_[static_cast<std::size_t>(a)].add(c[a]);
    if (spins) {
      const Vec3 w = state.omega[i] - snap.mean_spin[*l];
      for (int a = 0; a < 3; ++a) spin_[static_cast<std::size_t>(a)].add(w[a]);
    }
  }
  ++samples_;
}

}  // namespace granular::core::observables
