#pragma once
/// @file velocity_pdf.hpp
/// Distributions of peculiar velocities and spins (SPEC section 3, paper Fig. 2(d, f)):
/// histograms normalised to PDFs, the form ln(-ln p_hat) against ln|v| with p_hat = p(v)/p(0),
/// and its fitted slope (2 for a Gaussian, 1 for an exponential).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/core/observables/layer_grid.hpp"
#include "sim/core/observables/least_squares.hpp"
#include "sim/core/observer.hpp"
#include "sim/core/state.hpp"

namespace granular::core::observables {

/// A probability density on bins: density_k = n_k / (N_total * width_k), where N_total counts
/// every sample offered, including those outside the range; error_k = sqrt(n_k) / (N_total *
/// width_k) (Poisson). Integrates to the fraction of samples inside the range.
struct Pdf {
  std::vector<double> edges;    ///< bins + 1 edges
  std::vector<double> centres;  ///< arithmetic (linear bins) or geometric (log bins) centres
  std::vector<double> density;
  std::vector<double> error;
  std::vector<std::uint64_t> counts;
  std::uint64_t total = 0;  ///< all samples, in range or not
};

/// Fixed-range histogram with equal-width bins.
class Histogram {
 public:
  /// Throws std::invalid_argument unless hi > lo and bins >= 1.
  Histogram(double lo, double hi, std::size_t bins);
  void add(double value);
  void add(const Histogram& other);  ///< same binning required
  [[nodiscard]] Pdf pdf() const;
  [[nodiscard]] double lo() const { return lo_; }
  [[nodiscard]] double hi() const { return hi_; }
  [[nodiscard]] std::size_t bins() const { return counts_.size(); }
  [[nodiscard]] std::uint64_t total() const { return total_; }
  [[nodiscard]] std::uint64_t underflow() const { return under_; }
  [[nodiscard]] std::uint64_t overflow() const { return over_; }
  [[nodiscard]] const std::vector<std::uint64_t>& counts() const { return counts_; }

 private:
  double lo_;
  double hi_;
  double inv_width_;
  std::vector<std::uint64_t> counts_;
  std::uint64_t total_ = 0;
  std::uint64_t under_ = 0;
  std::uint64_t over_ = 0;
};

/// The "stretched-exponential" form of a symmetric PDF.
/// For p(v) proportional to exp(-(|v|/c)^beta):  y = ln(-ln p_hat) = beta ln|v| - beta ln c,
/// so beta = 2 is Gaussian and beta = 1 exponential (the paper's Fig. 2(d, f) plot).
/// p(0) is the density of the central bin; p(|v|) is the mean of the bins at +v and -v. Points
/// with p_hat >= 1 or p_hat == 0 are omitted (the logarithm is undefined there).
/// Bin averaging biases p_hat by O(w^2 p''/p) for a smooth PDF (4e-4 for a Gaussian with
/// w = 0.1 s.d.), but by O(w) at a cusp: for exp(-|v|) the central bin underestimates p(0) by
/// the relative amount ~ w/4, which raises the fitted slope (by 0.024 over [0.5, 3] at w = 0.1).
struct StretchedForm {
  double p0 = 0.0;
  double p0_error = 0.0;      ///< Poisson error of the central bin
  std::vector<double> abs_v;  ///< |v| at the folded bin centres
  std::vector<double> ln_abs_v;
  std::vector<double> p;        ///< folded density p(|v|)
  std::vector<double> p_error;  ///< its Poisson error
  std::vector<double> y;        ///< ln(-ln p_hat)
  std::vector<double> y_error;  ///< sigma_p / (p |ln p_hat|): the point's own error only
};

/// Builds the stretched form from a histogram whose range is symmetric about 0 with an odd bin
/// count (so one bin is centred on 0); throws std::invalid_argument otherwise.
[[nodiscard]] StretchedForm stretched_form(const Histogram& histogram);

/// Slope beta of y = ln(-ln p_hat) against ln|v| over v_lo <= |v| <= v_hi.
struct StretchedFit {
  double exponent = 0.0;        ///< beta (2 = Gaussian)
  double exponent_error = 0.0;  ///< sqrt(fit_error^2 + p0_error^2)
  double fit_error = 0.0;       ///< weighted least squares with the points' own Poisson errors
  double p0_error = 0.0;        ///< half the change of beta when p(0) moves by -+ its error
  LinearFit fit;                ///< y = intercept + exponent * ln|v|
  double v_lo = 0.0;
  double v_hi = 0.0;
};

/// Weighted least-squares fit (see StretchedFit). The error of p(0) is common to every point
/// and matters most at small |v|, where -ln p_hat is small; it is propagated by refitting with
/// p(0) -+ p0_error. Throws std::invalid_argument for fewer than 3 points in range.
[[nodiscard]] StretchedFit fit_stretched_exponent(const StretchedForm& form, double v_lo,
                                                  double v_hi);

struct VelocityPdfOptions {
  /// Peculiar velocity c = v - (layer mean of v in this sample); spins likewise relative to the
  /// layer mean spin. Layers on this grid (use count = 1 for the box mean).
  LayerGrid grid;
  double affine_shear_rate = 0.0;  ///< subtract gamma z e_x before the layer mean (see profiles)
  double velocity_range = 5.0;     ///< histogram range [-r, r] for each component of c
  double spin_range = 5.0;         ///< histogram range [-r, r] for each spin component
  std::size_t bins = 101;          ///< odd, so a bin is centred on 0
  bool restrict_to_slab = false;   ///< only particles with slab_lo <= z < slab_hi
  double slab_lo = 0.0;
  double slab_hi = 0.0;
  bool production_only = true;
};

/// Accumulates the PDFs of c_x, c_y, c_z and of the three peculiar spin components.
class VelocityPdfObserver : public Observer {
 public:
  explicit VelocityPdfObserver(VelocityPdfOptions options);
  void on_sample(const Sample& s) override;
  void add(const ParticleState& state);
  [[nodiscard]] const std::array<Histogram, 3>& velocity() const { return velocity_; }
  [[nodiscard]] const std::array<Histogram, 3>& spin() const { return spin_; }
  [[nodiscard]] std::size_t samples() const { return samples_; }

 private:
  VelocityPdfOptions options_;
  std::array<Histogram, 3> velocity_;
  std::array<Histogram, 3> spin_;
  std::size_t samples_ = 0;
};

}  // namespace granular::core::observables
