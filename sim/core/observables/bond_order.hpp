#pragma once
/// @file bond_order.hpp
/// Bond-orientational order Q_l (Steinhardt, Nelson & Ronchetti 1983, Phys. Rev. B 28, 784):
/// bonds join pairs closer than a cutoff r_c (SPEC: 1.2 sigma; a parameter, always reported),
/// found with a cell list under periodic / Lees-Edwards minimum images.
#include <complex>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/core/observables/block_averager.hpp"
#include "sim/core/observer.hpp"
#include "sim/core/state.hpp"
#include "sim/core/vec.hpp"

namespace granular::core::observables {

/// Neighbour cutoff of SPEC section 3 (paper Sec. III), in units of sigma.
inline constexpr double kDefaultBondCutoff = 1.2;

/// One bond i < j with r = minimum-image (x_j - x_i).
struct Bond {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  Vec3 r = Vec3::Zero();
};

/// All pairs with |r| < cutoff, using a cell list (cells >= cutoff wide) that shifts the x range
/// of the neighbour cells across the z faces by the Lees-Edwards offset. O(N) for fixed density.
/// Bonds are ordered by i, then j. Requires cutoff > 0 and every box edge >= 2 cutoff (else
/// std::invalid_argument: the minimum image would not be unique). Positions must be wrapped
/// into the box (ParticleState convention); small excursions are tolerated.
[[nodiscard]] std::vector<Bond> find_bonds(std::span<const Vec3> x, const Box& box,
                                           double cutoff = kDefaultBondCutoff);

/// O(N^2) reference twin of find_bonds (same output, same order); for tests.
[[nodiscard]] std::vector<Bond> find_bonds_brute_force(std::span<const Vec3> x, const Box& box,
                                                       double cutoff = kDefaultBondCutoff);

/// Y_lm(theta, phi) of the direction of r for m = 0..l (theta from the z axis, phi the azimuth
/// in the x-y plane): sqrt((2l+1)/(4 pi) (l-m)!/(l+m)!) P_l^m(cos theta) e^{i m phi}, with
/// P_l^m from Boost's recurrence (boost::math::legendre_next) and sin^m(theta) e^{i m phi} =
/// ((x + i y)/|r|)^m, so no trigonometric calls. Orthonormal on the sphere, Condon-Shortley
/// phase as in boost::math::spherical_harmonic; Y_{l,-m} = (-1)^m conj(Y_lm).
/// Throws std::invalid_argument for r = 0 or l < 0.
[[nodiscard]] std::vector<std::complex<double>> spherical_harmonics_nonnegative_m(int l,
                                                                                  const Vec3& r);
/// Same into y[0..l] (y.size() >= l + 1), without allocating.
void spherical_harmonics_into(int l, const Vec3& r, std::span<std::complex<double>> y);
/// boost::math::spherical_harmonic(l, m, theta, phi) of the direction of r: the slow reference
/// twin of spherical_harmonics_nonnegative_m (tests compare the two).
[[nodiscard]] std::complex<double> spherical_harmonic_reference(int l, int m, const Vec3& r);

/// Bond-order parameter of degree l.
struct BondOrder {
  int l = 6;
  std::size_t bonds = 0;                  ///< N_b
  double q = 0.0;                         ///< Q_l (NaN when N_b = 0)
  double q_sqrt_nb = 0.0;                 ///< Q_l sqrt(N_b); rms 1 for uncorrelated bonds
  std::vector<std::complex<double>> qlm;  ///< bond average of Y_lm, m = -l..l (index m + l)
};

/// \f[ \bar Q_{lm} = \frac{1}{N_b} \sum_{bonds} Y_{lm}(\theta, \phi), \qquad
///     Q_l = \Big[\frac{4\pi}{2l+1} \sum_{m=-l}^{l} |\bar Q_{lm}|^2\Big]^{1/2} \f]
/// (Steinhardt, Nelson & Ronchetti 1983; seed paper Sec. III), with theta the
/// polar angle from the gradient axis z and phi the azimuth in the x-y plane; Y_lm from
/// spherical_harmonics_nonnegative_m(). Bond vectors need not be normalised (zero vectors throw).
/// For even l a bond and its reverse give the same Y_lm, so each pair is counted once.
/// Reference values (THEORY.md 1.9): FCC 0.5745, HCP 0.4848, BCC(8) 0.6285, SC 0.3536 for
/// l = 6; random bonds give N_b Q_6^2 ~ chi^2_13 / 13.
[[nodiscard]] BondOrder bond_order(std::span<const Vec3> bond_vectors, int l = 6);
/// Same, from bonds.
[[nodiscard]] BondOrder bond_order(std::span<const Bond> bonds, int l = 6);

/// Bonds whose midpoint x_i + r/2 lies in the z-slab [z_lo, z_hi) (midpoint z folded into the
/// periodic box [-Lz/2, Lz/2) first).
[[nodiscard]] std::vector<Bond> bonds_in_slab(std::span<const Bond> bonds, std::span<const Vec3> x,
                                              const Box& box, double z_lo, double z_hi);

struct ZSlab {
  double z_lo = 0.0;
  double z_hi = 0.0;
};

struct BondOrderOptions {
  double cutoff = kDefaultBondCutoff;  ///< r_c in state length units
  std::vector<int> degrees = {6};      ///< l values (even)
  std::vector<ZSlab> slabs;            ///< regions besides the whole box
  std::size_t block_count = BlockAverager::kDefaultBlocks;
  bool production_only = true;
  bool keep_series = true;  ///< store the per-sample values
};

/// Per-sample record: for each region (0 = whole box, then the slabs) and each degree.
struct BondOrderSample {
  double t = 0.0;
  std::vector<std::size_t> bonds;  ///< [region]
  std::vector<double> q;           ///< [region * degrees + d]
  std::vector<double> q_sqrt_nb;   ///< [region * degrees + d]
  /// Bond average of Y_lm, m = -l..l (index m + l), [region * degrees + d]; zeros for N_b = 0.
  std::vector<std::vector<std::complex<double>>> qlm;
};

/// Q_l of the bonds of several regions of one sample pooled, from each region's N_b and bond
/// average of Y_lm (sum N_b,r Q_lm,r / sum N_b,r): equal to bond_order() of the union of their
/// bonds when the regions are disjoint (slabs that do not overlap). `degree` indexes the
/// sample's degrees (of which there are `degrees`). Throws std::out_of_range for a region
/// index beyond the sample's.
[[nodiscard]] BondOrder pooled_bond_order(const BondOrderSample& sample,
                                          std::span<const std::size_t> regions,
                                          std::size_t degree, std::size_t degrees);

struct BondOrderSummary {
  double cutoff = 0.0;
  std::vector<int> degrees;
  std::vector<ZSlab> slabs;
  std::size_t samples = 0;
  std::vector<Estimate> bonds;      ///< mean N_b per region
  std::vector<Estimate> q;          ///< sample mean of Q_l, [region * degrees + d]
  std::vector<Estimate> q_sqrt_nb;  ///< sample mean of Q_l sqrt(N_b)
};

/// Q_l of the whole box and of z-slabs at every sample, block-averaged over samples.
class BondOrderObserver : public Observer {
 public:
  explicit BondOrderObserver(BondOrderOptions options);
  void on_sample(const Sample& s) override;
  BondOrderSample add(const ParticleState& state);
  [[nodiscard]] BondOrderSummary summary() const;
  [[nodiscard]] const std::vector<BondOrderSample>& series() const { return series_; }

 private:
  BondOrderOptions options_;
  BlockAverager averager_;  ///< [regions (N_b) | regions*degrees (q) | regions*degrees (q sqrt)]
  std::vector<BondOrderSample> series_;
};

}  // namespace granular::core::observables
