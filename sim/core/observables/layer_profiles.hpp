#pragma once
/// @file layer_profiles.hpp
/// Layer profiles along the gradient axis z (SPEC section 3, paper Sec. III): solid fraction,
/// mean velocity, translational temperatures T_x, T_y, T_z, mean spin and rotational
/// temperatures, averaged over many configurations with block-averaged standard errors.
///
/// Units: whatever the state uses (reduced: length sigma, time 1/gamma_dot, so T values are
/// T* = T/(sigma gamma_dot)^2 and Theta values are Theta* directly).
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "sim/core/observables/block_averager.hpp"
#include "sim/core/observables/layer_grid.hpp"
#include "sim/core/observer.hpp"
#include "sim/core/state.hpp"
#include "sim/core/vec.hpp"

namespace granular::core::observables {

/// Per-layer moments of one configuration.
/// Particles are assigned to the layer holding their centre, except for the solid fraction,
/// which slices each sphere exactly between the layer planes.
struct LayerSnapshot {
  std::vector<double> solid_fraction;  ///< sliced sphere volume / layer volume
  std::vector<std::size_t> count;      ///< particle centres in the layer
  std::vector<Vec3> mean_velocity;     ///< lab-frame layer mean (0 for an empty layer)
  std::vector<Vec3> mean_relative;     ///< layer mean of c = v - gamma z e_x (see below)
  std::vector<Vec3> velocity_m2;       ///< sum over the layer of (c - mean c)^2, per component
  std::vector<Vec3> mean_spin;         ///< layer mean spin (0 when empty or no spins)
  std::vector<Vec3> spin_m2;           ///< sum over the layer of (omega - mean omega)^2
};

/// Volume of a sphere of radius R, centre zc, lying between the planes z = a and z = b (a < b):
/// V = V_<(b - zc) - V_<(a - zc), with the cap volume below a plane at height u above the centre
/// \f[ V_<(u) = \pi (R + u)^2 (2R - u) / 3, \quad u \in [-R, R] \f]
/// (elementary geometry). Units: length^3.
[[nodiscard]] double sphere_slab_volume(double zc, double radius, double a, double b);

/// Per-layer moments of one configuration.
/// @param x, v positions (wrapped) and velocities; omega spins (may be empty)
/// @param area box cross-section Lx * Ly (layer volume = area * grid.width())
/// @param diameter sphere diameter (1 in reduced units)
/// @param affine_shear_rate gamma: layer temperatures use c = v - gamma z e_x before the layer
///   mean is removed. Relative to the plain layer mean (gamma = 0) this removes the in-layer
///   shear contribution gamma^2 w^2 / 12 to T_x for layers of width w (simple shear). 0: plain.
[[nodiscard]] LayerSnapshot layer_snapshot(const LayerGrid& grid, std::span<const Vec3> x,
                                           std::span<const Vec3> v, std::span<const Vec3> omega,
                                           double area, double diameter, double affine_shear_rate);

struct LayerProfileOptions {
  LayerGrid grid;
  double kappa = 0.4;              ///< I = kappa m sigma^2 / 4
  double diameter = 1.0;           ///< sigma in state units
  double affine_shear_rate = 0.0;  ///< see layer_snapshot()
  std::size_t block_count = BlockAverager::kDefaultBlocks;    ///< minimum blocks for the error bars
  bool production_only = true;     ///< on_sample ignores equilibration samples
};

/// Time-averaged profiles, one entry per layer.
///
/// Estimators (per sample s, layer l with n particles):
/// - solid fraction and count: plain sample means;
/// - velocity: pooled mean sum(v)/sum(n);
/// - T_a = pooled within-layer variance sum_s M2_a / sum_s (n - 1) of c_a about the sample's
///   layer mean (unbiased for independent velocities); T = (T_x + T_y + T_z)/3;
/// - Theta_a = kappa sigma^2 <(omega_a - mean omega_a)^2> / 4 (same pooling), so that
///   Theta = (Theta_x + Theta_y + Theta_z)/3 = kappa sigma^2 <|omega - mean omega|^2>/12 and, in
///   reduced units, Theta_z = Theta_z* = kappa <(omega_z - mean omega_z)^2> / (4 gamma_dot^2)
///   (SPEC section 3). The rotational entries are NaN when the states carry no spins.
struct LayerProfile {
  LayerGrid grid;
  std::vector<double> z;  ///< layer centres
  std::size_t samples = 0;
  std::size_t blocks = 0;  ///< complete blocks behind the error bars
  std::vector<Estimate> solid_fraction;
  std::vector<Estimate> count;  ///< particles per layer per sample
  std::array<std::vector<Estimate>, 3> velocity;
  std::array<std::vector<Estimate>, 3> temperature;
  std::vector<Estimate> temperature_mean;
  std::array<std::vector<Estimate>, 3> spin;
  std::array<std::vector<Estimate>, 3> rotational_temperature;
  std::vector<Estimate> rotational_temperature_mean;  ///< Theta
};

/// On-line accumulator of layer profiles (an Observer; add() also serves off-line analysis).
class LayerProfileObserver : public Observer {
 public:
  explicit LayerProfileObserver(LayerProfileOptions options);
  void on_sample(const Sample& s) override;
  /// Adds one configuration regardless of the production flag.
  void add(const ParticleState& state);
  [[nodiscard]] LayerProfile result() const;
  [[nodiscard]] const LayerProfileOptions& options() const { return options_; }

 private:
  LayerProfileOptions options_;
  BlockAverager averager_;
  std::vector<double> values_;
  std::vector<double> weights_;
};

}  // namespace granular::core::observables
