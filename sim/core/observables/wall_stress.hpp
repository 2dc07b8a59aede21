#pragma once
/// @file wall_stress.hpp
/// The wall-stress signal of bounded shear (paper Sec. IV, Figs. 10, 14, 16): for each wall, the
/// momentum that grain collisions deliver to it, summed into bins of a fixed interval, as a
/// stress on the wall's face in the paper's units,
///   P*_az(wall) = side * J_a / (bin * Lx Ly) * (pi/6),   a = x, y, z,
/// with side = -1 (bottom) or +1 (top) and J the momentum delivered to the wall in the bin
/// (reduced units m = sigma = 1, time 1/gamma_dot; the factor pi/6 turns m/sigma^3 into rho_p).
/// With this sign both walls report the pressure-tensor components of the grains next to them:
/// P*_zz > 0 when the grains push on the wall, P*_xz < 0 for shear with u_x growing with z.
/// The effective friction of a wall is -P*_xz / P*_zz.
///
/// The observer also keeps the energy budget per bin: the power the walls put in (the impulse
/// on the grains times the wall velocity) and the rate of energy dissipation in all collisions
/// (grain pairs and grain-wall, each in its own frame), which balance in a steady state.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sim/core/observer.hpp"

namespace granular::core::observables {

class WallStress : public Observer {
 public:
  /// @param bin    bin width (reduced time, > 0); bins are [start + k bin, start + (k+1) bin)
  /// @param area   wall area Lx Ly (reduced)
  /// @param start  time of the first bin's start (production start); earlier collisions ignored
  /// @param driven  the top wall is loaded and spring-driven (DEM): the series also hold its
  ///                 time-averaged displacement (top_x, top_z), velocity (top_vx, top_vz) and
  ///                 spring force as a stress on its face (spring_star = F_s / area * pi/6,
  ///                 the units of P*; it balances -P_xz_top on average)
  WallStress(double bin, double area, double start, bool driven = false);

  void on_collision(const CollisionRecord& c) override;
  /// DEM: the step's impulse counts like a collision's; `collisions_*` then counts the contacts
  /// that began, and the dissipation series stays 0 (the DEM engine does not report it).
  void on_wall_impulse(const WallImpulse& w) override;

  /// Closes every bin that ends at or before t (empty bins included), e.g. at a sample.
  void close_bins_until(double t);

  /// Named series, one value per closed bin: t (bin centre), P_xz_bottom, P_yz_bottom,
  /// P_zz_bottom, the same for top, power_in, dissipation (both per unit time, reduced),
  /// collisions_bottom, collisions_top.
  [[nodiscard]] const std::map<std::string, std::vector<double>>& series() const { return series_; }
  [[nodiscard]] std::size_t closed_bins() const { return series_.at("t").size(); }

  /// Restart: the series and the open bin's sums.
  [[nodiscard]] std::vector<double> open_bin_state() const;
  void restore(std::map<std::string, std::vector<double>> series, const std::vector<double>& open);

  [[nodiscard]] double bin() const { return bin_; }

 private:
  void close_bin();

  double bin_, area_, start_;
  std::int64_t index_ = 0;  ///< the open bin
  std::array<Vec3, 2> impulse_{Vec3::Zero(), Vec3::Zero()};
  std::array<double, 2> count_{0.0, 0.0};
  double power_in_ = 0.0, dissipated_ = 0.0;
  bool driven_ = false;
  std::array<double, 6> drive_{};  ///< sums of dt * (x, z, v_x, v_z, F_s) and of dt
  std::map<std::string, std::vector<double>> series_;
};

}  // namespace granular::core::observables
