#include "sim/core/observables/bond_order.hpp"

#include <algorithm>
#include <array>
#include <boost/math/special_functions/factorials.hpp>
#include <boost/math/special_functions/legendre.hpp>
#include <boost/math/special_functions/spherical_harmonic.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "sim/core/constants.hpp"
#include "sim/core/observables/periodic_geometry.hpp"

namespace granular::core::observables {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_box(const Box& box, double cutoff) {
  if (!(cutoff > 0.0)) throw std::invalid_argument("find_bonds: cutoff must be > 0");
  for (int d = 0; d < 3; ++d) {
    if (!(box.length[d] >= 2.0 * cutoff)) {
      throw std::invalid_argument("find_bonds: box edge " + std::to_string(box.length[d]) +
                                  " < 2 * cutoff " + std::to_string(cutoff) +
                                  " (minimum image not unique)");
    }
  }
}

long floor_div(long a, long n) { return a >= 0 ? a / n : -((-a + n - 1) / n); }

struct CellRange {
  long first = 0;
  long last = -1;  ///< inclusive
};

/// Cells (unwrapped indices) that cover [p - r, p + r] on an axis of length L starting at -L/2.
CellRange cover(double p, double r, double length, double cell, long n) {
  CellRange c;
  c.first = static_cast<long>(std::floor((p - r + 0.5 * length) / cell));
  c.last = static_cast<long>(std::floor((p + r + 0.5 * length) / cell));
  if (c.last - c.first + 1 >= n) {  // the interval covers the whole axis: every cell once
    c.first = 0;
    c.last = n - 1;
  }
  return c;
}

}  // namespace

std::vector<Bond> find_bonds(std::span<const Vec3> x, const Box& box, double cutoff) {
  check_box(box, cutoff);
  if (x.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("find_bonds: too many particles");
  }
  const std::size_t n = x.size();
  std::vector<Vec3> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = fold_into_box(x[i], box);

  std::array<long, 3> nc{};
  std::array<double, 3> cw{};
  for (int d = 0; d < 3; ++d) {
    nc[static_cast<std::size_t>(d)] =
        std::max(1L, static_cast<long>(std::floor(box.length[d] / cutoff)));
    cw[static_cast<std::size_t>(d)] =
        box.length[d] / static_cast<double>(nc[static_cast<std::size_t>(d)]);
  }
  auto cell_coord = [&](double q, int d) {
    const auto ud = static_cast<std::size_t>(d);
    auto c = static_cast<long>(std::floor((q + 0.5 * box.length[d]) / cw[ud]));
    return std::clamp(c, 0L, nc[ud] - 1);
  };
  auto cell_index = [&](long cx, long cy, long cz) {
    return static_cast<std::size_t>((cz * nc[1] + cy) * nc[0] + cx);
  };
  // Counting sort of particles into cells.
  const auto n_cells = static_cast<std::size_t>(nc[0] * nc[1] * nc[2]);
  std::vector<std::size_t> cell_of(n);
  std::vector<std::size_t> start(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] = cell_index(cell_coord(p[i][0], 0), cell_coord(p[i][1], 1), cell_coord(p[i][2], 2));
    ++start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) start[c + 1] += start[c];
  std::vector<std::uint32_t> sorted(n);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  const double rc2 = cutoff * cutoff;
  const double lx = box.length[kFlow];
  const double ly = box.length[kVorticity];
  const double lz = box.length[kGradient];
  std::vector<Bond> bonds;
  bonds.reserve(8 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& pi = p[i];
    // z cells: unwrapped index kz = jz + b nz, b the gradient image of the neighbour.
    const auto zr_first = static_cast<long>(std::floor((pi[2] - cutoff + 0.5 * lz) / cw[2]));
    const auto zr_last = static_cast<long>(std::floor((pi[2] + cutoff + 0.5 * lz) / cw[2]));
    const CellRange yr = cover(pi[1], cutoff, ly, cw[1], nc[1]);
    for (long kz = zr_first; kz <= zr_last; ++kz) {
      const long b = floor_div(kz, nc[2]);
      if (box.bounded && b != 0) continue;  // between walls z is not periodic
      const long jz = kz - b * nc[2];
      const double bd = static_cast<double>(b);
      const double shift_x = bd * box.le_offset;  // image of j: x_j + b * offset
      const CellRange xr = cover(pi[0] - shift_x, cutoff, lx, cw[0], nc[0]);
      for (long ky = yr.first; ky <= yr.last; ++ky) {
        const long jy = ((ky % nc[1]) + nc[1]) % nc[1];
        for (long kx = xr.first; kx <= xr.last; ++kx) {
          const long jx = ((kx % nc[0]) + nc[0]) % nc[0];
          const std::size_t c = cell_index(jx, jy, jz);
          for (std::size_t s = start[c]; s < start[c + 1]; ++s) {
            const std::uint32_t j = sorted[s];
            if (j <= i) continue;
            const Vec3& pj = p[j];
            Vec3 r;
            r[2] = pj[2] + bd * lz - pi[2];
            r[0] = wrap_centred(pj[0] + shift_x - pi[0], lx);
            r[1] = wrap_centred(pj[1] - pi[1], ly);
            if (r.squaredNorm() < rc2) bonds.push_back(Bond{static_cast<std::uint32_t>(i), j, r});
          }
        }
      }
    }
  }
  std::sort(bonds.begin(), bonds.end(),
            [](const Bond& a, const Bond& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  return bonds;
}

std::vector<Bond> find_bonds_brute_force(std::span<const Vec3> x, const Box& box, double cutoff) {
  check_box(box, cutoff);
  const std::size_t n = x.size();
  std::vector<Vec3> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = fold_into_box(x[i], box);
  const double rc2 = cutoff * cutoff;
  std::vector<Bond> bonds;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Vec3 r = minimum_image(p[j] - p[i], box);
      if (r.squaredNorm() < rc2) {
        bonds.push_back(Bond{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), r});
      }
    }
  }
  return bonds;
}

std::vector<std::complex<double>> spherical_harmonics_nonnegative_m(int l, const Vec3& r) {
  std::vector<std::complex<double>> y(static_cast<std::size_t>(std::max(l, 0)) + 1);
  spherical_harmonics_into(l, r, y);
  return y;
}

namespace {

/// c_m = sqrt((2l+1)/(4 pi) (l-m)!/(l+m)!) (-1)^m (2m-1)!!: the normalisation of Y_lm times
/// P_m^m / sin^m(theta) (Condon-Shortley phase, as in Boost). Computed once per l.
std::vector<double> harmonic_coefficients(int l) {
  std::vector<double> c(static_cast<std::size_t>(l) + 1);
  for (int m = 0; m <= l; ++m) {
    const double n_lm = std::sqrt((2.0 * l + 1.0) / (4.0 * kPi) *
                                  boost::math::factorial<double>(static_cast<unsigned>(l - m)) /
                                  boost::math::factorial<double>(static_cast<unsigned>(l + m)));
    const double pmm =
        m == 0 ? 1.0 : boost::math::double_factorial<double>(static_cast<unsigned>(2 * m - 1));
    c[static_cast<std::size_t>(m)] = (m % 2 == 0 ? 1.0 : -1.0) * n_lm * pmm;
  }
  return c;
}

void harmonics_with_coefficients(int l, std::span<const double> c, const Vec3& r,
                                 std::span<std::complex<double>> y) {
  const double norm = r.norm();
  if (!(norm > 0.0)) throw std::invalid_argument("spherical_harmonics: zero-length vector");
  const double x = std::clamp(r[kGradient] / norm, -1.0, 1.0);  // cos theta
  // w = sin(theta) e^{i phi} = (r_x + i r_y) / |r|, so w^m = sin^m(theta) e^{i m phi}.
  const std::complex<double> w(r[kFlow] / norm, r[kVorticity] / norm);
  std::complex<double> w_m = 1.0;
  for (int m = 0; m <= l; ++m) {
    // P_n^m / sin^m(theta) upward in degree n from n = m with Boost's three-term recurrence
    // legendre_next (linear in P, so the common factor sin^m passes through).
    double p_prev = 1.0;
    double p = 1.0;
    if (l > m) {
      p = x * (2.0 * m + 1.0);  // P_{m+1}^m / P_m^m
      for (int n = m + 1; n < l; ++n) {
        const double next = boost::math::legendre_next(static_cast<unsigned>(n),
                                                       static_cast<unsigned>(m), x, p, p_prev);
        p_prev = p;
        p = next;
      }
    }
    y[static_cast<std::size_t>(m)] = c[static_cast<std::size_t>(m)] * p * w_m;
    w_m *= w;
  }
}

}  // namespace

void spherical_harmonics_into(int l, const Vec3& r, std::span<std::complex<double>> y) {
  if (l < 0) throw std::invalid_argument("spherical_harmonics: l must be >= 0");
  if (y.size() < static_cast<std::size_t>(l) + 1) {
    throw std::invalid_argument("spherical_harmonics: output span too short");
  }
  harmonics_with_coefficients(l, harmonic_coefficients(l), r, y);
}

std::complex<double> spherical_harmonic_reference(int l, int m, const Vec3& r) {
  const double norm = r.norm();
  if (!(norm > 0.0)) throw std::invalid_argument("spherical_harmonic_reference: zero vector");
  const double theta = std::acos(std::clamp(r[kGradient] / norm, -1.0, 1.0));
  const double phi = std::atan2(r[kVorticity], r[kFlow]);
  return boost::math::spherical_harmonic(static_cast<unsigned>(l), m, theta, phi);
}

namespace {

/// Q_l from the sums over N_b bonds of Y_lm, m = 0..l (sum.size() = l + 1); the negative m
/// follow from Y_{l,-m} = (-1)^m conj(Y_lm).
BondOrder bond_order_from_sums(int l, std::span<const std::complex<double>> sum, std::size_t bonds) {
  const auto ul = static_cast<std::size_t>(l);
  BondOrder out;
  out.l = l;
  out.bonds = bonds;
  out.qlm.assign(2 * ul + 1, {0.0, 0.0});
  if (bonds == 0) {
    out.q = kNaN;
    out.q_sqrt_nb = kNaN;
    return out;
  }
  const double inv = 1.0 / static_cast<double>(bonds);
  double s = 0.0;
  for (int m = 0; m <= l; ++m) {
    const std::complex<double> q = sum[static_cast<std::size_t>(m)] * inv;
    out.qlm[static_cast<std::size_t>(l + m)] = q;
    out.qlm[static_cast<std::size_t>(l - m)] = (m % 2 == 0 ? 1.0 : -1.0) * std::conj(q);
    s += (m == 0 ? 1.0 : 2.0) * std::norm(q);
  }
  out.q = std::sqrt(4.0 * kPi / (2.0 * l + 1.0) * s);
  out.q_sqrt_nb = out.q * std::sqrt(static_cast<double>(bonds));
  return out;
}

}  // namespace

BondOrder bond_order(std::span<const Vec3> bond_vectors, int l) {
  if (l < 0) throw std::invalid_argument("bond_order: l must be >= 0");
  const auto ul = static_cast<std::size_t>(l);
  std::vector<std::complex<double>> sum(ul + 1, {0.0, 0.0});  // m = 0..l
  std::vector<std::complex<double>> y(ul + 1);
  const std::vector<double> coeff = harmonic_coefficients(l);
  for (const Vec3& r : bond_vectors) {
    harmonics_with_coefficients(l, coeff, r, y);
    for (std::size_t m = 0; m <= ul; ++m) sum[m] += y[m];
  }
  return bond_order_from_sums(l, sum, bond_vectors.size());
}

BondOrder bond_order(std::span<const Bond> bonds, int l) {
  std::vector<Vec3> r(bonds.size());
  for (std::size_t k = 0; k < bonds.size(); ++k) r[k] = bonds[k].r;
  return bond_order(r, l);
}

std::vector<Bond> bonds_in_slab(std::span<const Bond> bonds, std::span<const Vec3> x,
                                const Box& box, double z_lo, double z_hi) {
  std::vector<Bond> out;
  const double lz = box.length[kGradient];
  for (const Bond& b : bonds) {
    const double zm = wrap_centred(x[b.i][kGradient] + 0.5 * b.r[kGradient], lz);
    if (zm >= z_lo && zm < z_hi) out.push_back(b);
  }
  return out;
}

BondOrder pooled_bond_order(const BondOrderSample& sample, std::span<const std::size_t> regions,
                            std::size_t degree, std::size_t degrees) {
  if (degree >= degrees) throw std::out_of_range("pooled_bond_order: degree index out of range");
  std::vector<std::complex<double>> sum;  // m = 0..l: sum over regions of N_b,r Q_lm,r
  std::size_t bonds = 0;
  int l = 0;
  for (const std::size_t r : regions) {
    const std::size_t k = r * degrees + degree;
    if (r >= sample.bonds.size() || k >= sample.qlm.size())
      throw std::out_of_range("pooled_bond_order: region index beyond the sample's");
    const auto& q = sample.qlm[k];  // m = -l..l
    if (sum.empty()) {
      l = static_cast<int>((q.size() - 1) / 2);
      sum.assign(static_cast<std::size_t>(l) + 1, {0.0, 0.0});
    }
    if (q.size() != 2 * sum.size() - 1) throw std::invalid_argument("pooled_bond_order: degrees differ");
    const auto nb = static_cast<double>(sample.bonds[r]);
    for (std::size_t m = 0; m < sum.size(); ++m) sum[m] += nb * q[sum.size() - 1 + m];
    bonds += sample.bonds[r];
  }
  if (sum.empty()) sum.assign(1, {0.0, 0.0});
  return bond_order_from_sums(l, sum, bonds);
}

BondOrderObserver::BondOrderObserver(BondOrderOptions options)
    : options_(std::move(options)),
      averager_((1 + options_.slabs.size()) * (1 + 2 * options_.degrees.size()),
                options_.block_count) {
  if (options_.degrees.empty()) throw std::invalid_argument("BondOrderObserver: no degrees");
}

void BondOrderObserver::on_sample(const Sample& s) {
  if (options_.production_only && !s.production) return;
  add(s.state);
}

BondOrderSample BondOrderObserver::add(const ParticleState& state) {
  const std::size_t regions = 1 + options_.slabs.size();
  const std::size_t nd = options_.degrees.size();
  const std::vector<Bond> all = find_bonds(state.x, state.box, options_.cutoff);
  BondOrderSample rec;
  rec.t = state.time;
  rec.bonds.resize(regions);
  rec.q.resize(regions * nd);
  rec.q_sqrt_nb.resize(regions * nd);
  rec.qlm.resize(regions * nd);
  std::vector<double> values(averager_.dimension(), 0.0);
  std::vector<double> weights(averager_.dimension(), 0.0);
  for (std::size_t r = 0; r < regions; ++r) {
    std::vector<Bond> subset;
    if (r > 0) {
      const ZSlab& sl = options_.slabs[r - 1];
      subset = bonds_in_slab(all, state.x, state.box, sl.z_lo, sl.z_hi);
    }
    const std::vector<Bond>& use = r == 0 ? all : subset;
    rec.bonds[r] = use.size();
    values[r] = static_cast<double>(use.size());
    weights[r] = 1.0;
    for (std::size_t d = 0; d < nd; ++d) {
      const BondOrder bo = bond_order(std::span<const Bond>(use), options_.degrees[d]);
      const std::size_t k = r * nd + d;
      rec.q[k] = bo.q;
      rec.q_sqrt_nb[k] = bo.q_sqrt_nb;
      rec.qlm[k] = bo.qlm;
      const double w = use.empty() ? 0.0 : 1.0;
      values[regions + k] = use.empty() ? 0.0 : bo.q;
      weights[regions + k] = w;
      values[regions + regions * nd + k] = use.empty() ? 0.0 : bo.q_sqrt_nb;
      weights[regions + regions * nd + k] = w;
    }
  }
  averager_.add(values, weights);
  if (options_.keep_series) series_.push_back(rec);
  return rec;
}

BondOrderSummary BondOrderObserver::summary() const {
  const std::size_t regions = 1 + options_.slabs.size();
  const std::size_t nd = options_.degrees.size();
  BondOrderSummary s;
  s.cutoff = options_.cutoff;
  s.degrees = options_.degrees;
  s.slabs = options_.slabs;
  s.samples = averager_.samples();
  for (std::size_t r = 0; r < regions; ++r) s.bonds.push_back(averager_.estimate(r));
  for (std::size_t k = 0; k < regions * nd; ++k) {
    s.q.push_back(averager_.estimate(regions + k));
    s.q_sqrt_nb.push_back(averager_.estimate(regions + regions * nd + k));
  }
  return s;
}

}  // namespace granular::core::observables
