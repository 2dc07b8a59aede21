#pragma once
/// @file mixing.hpp
/// Light/dark mixing (SPEC section 3, seed Eqs. 16-18, THEORY.md 1.8): the fraction of one
/// species per z layer over time, its projection A1(t) on the slowest Fourier mode, and the
/// decay rate of A1 converted to a gradient-direction diffusion coefficient D*.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/core/observables/layer_grid.hpp"
#include "sim/core/observables/least_squares.hpp"
#include "sim/core/observer.hpp"
#include "sim/core/state.hpp"

namespace granular::core::observables {

/// Which Fickian solution the box follows (THEORY.md 1.8).
enum class MixingGeometry {
  kPeriodic,     ///< Lees-Edwards / periodic z: slowest mode sin(2 pi z*), rate 4 pi^2 sigma*^2 D*
  kNoFluxWalls,  ///< walls at z* = +-1/2: slowest mode sin(pi z*), rate pi^2 sigma*^2 D*
};

/// Fraction of particles of `species` among those with centres in each layer (NaN for an
/// empty layer).
[[nodiscard]] std::vector<double> species_fraction(const LayerGrid& grid, std::span<const Vec3> x,
                                                   std::span<const std::uint8_t> species,
                                                   std::uint8_t which);

/// Projection of a layered profile Phi*(z) on the slowest mode, with z* = (z - z_mid) / L in
/// [-1/2, 1/2] over the grid [z_lo, z_hi) (L = z_hi - z_lo):
/// \f[ A_1 = 2 \int_{-1/2}^{1/2} \Phi^*(z^*) \sin(q z^*) dz^*, \quad q = 2\pi \text{ (periodic) or
/// }
///     \pi \text{ (walls)} \f]
/// (THEORY.md 1.8 fitting recipe). Phi* is taken constant on each layer and the sine is
/// integrated exactly over it, so a step Phi* = [z* > 0] on layer boundaries gives exactly
/// 2/pi (both geometries). Phi* - 1/2 is projected (the constant has zero projection), and an
/// empty (NaN) layer counts as Phi* = 1/2. For a single smooth mode the layer average scales
/// A1 by sinc^2(q w*/2) (w* the layer width in z*), a constant that does not affect the decay
/// rate.
[[nodiscard]] double slowest_mode_amplitude(std::span<const double> fraction, const LayerGrid& grid,
                                            MixingGeometry geometry);

/// ln A1 = ln A1(0) - lambda t fitted over the points with t_lo <= t <= t_hi and A1 > 0;
/// D* = lambda / (q^2 sigma*^2) with sigma* = sigma / L_z, i.e. lambda = 4 pi^2 sigma*^2 D*
/// (periodic) or pi^2 sigma*^2 D* (walls) (THEORY.md 1.8).
/// With noise > 0 (the standard deviation of A1 itself, e.g. 1/sqrt(2N)) the fit is weighted
/// with sigma(ln A1) = noise / A1, which stops the noisy late points from dominating; with
/// noise = 0 it is ordinary least squares.
struct MixingDecayFit {
  LinearFit fit;            ///< of ln A1 against t
  double rate = 0.0;        ///< lambda
  double rate_error = 0.0;  ///< from the fit; A1(t) noise is correlated in time: a lower bound
  double diffusion = 0.0;   ///< D (units sigma^2 / time; D* in reduced units)
  double diffusion_error = 0.0;
  double t_lo = 0.0;
  double t_hi = 0.0;
};

/// @param lz box height along z; @param sigma particle diameter (1 in reduced units).
[[nodiscard]] MixingDecayFit fit_mixing_decay(std::span<const double> t, std::span<const double> a1,
                                              double lz, double sigma, MixingGeometry geometry,
                                              double t_lo, double t_hi, double noise = 0.0);

/// Automatic window: from the first sample to the last one before A1 first drops below
/// 3 * noise, weighted as above. A natural noise value is that of a fully mixed state,
/// sd(A1) ~ 1 / sqrt(2 N) for N particles of which half belong to the species (random
/// colours). Throws std::invalid_argument when fewer than 3 points remain.
[[nodiscard]] MixingDecayFit fit_mixing_decay_auto(std::span<const double> t,
                                                   std::span<const double> a1, double lz,
                                                   double sigma, MixingGeometry geometry,
                                                   double noise);

struct MixingOptions {
  LayerGrid grid;
  MixingGeometry geometry = MixingGeometry::kPeriodic;
  std::uint8_t species = 0;      ///< 0 = "light" (scene colouring kHalves puts it at z > 0)
  std::size_t record_every = 1;  ///< keep every k-th sample
  bool production_only = false;  ///< mixing starts at t = 0, so equilibration counts by default
};

struct MixingSeries {
  std::vector<double> z;  ///< layer centres
  std::vector<double> t;
  std::vector<std::vector<double>> fraction;  ///< [sample][layer]
  std::vector<double> a1;
};

class MixingObserver : public Observer {
 public:
  explicit MixingObserver(MixingOptions options);
  void on_sample(const Sample& s) override;
  void add(const ParticleState& state);
  [[nodiscard]] const MixingSeries& series() const { return series_; }
  [[nodiscard]] const MixingOptions& options() const { return options_; }

 private:
  MixingOptions options_;
  MixingSeries series_;
  std::size_t seen_ = 0;
};

}  // namespace granular::core::observables
