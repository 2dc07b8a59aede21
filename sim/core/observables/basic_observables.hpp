#pragma once
/// @file basic_observables.hpp
/// On-line bulk observables of a sheared (or homogeneous) granular gas, reduced units
/// (sigma = m = 1, time unit t_u = 1/gamma_dot for sheared scenes):
///  - temperature components T_aa = <c_a^2>, c = v - gamma_dot z e_x (peculiar velocity, paper axes);
///    T = (T_xx + T_yy + T_zz)/3, equal to T* = theta/(sigma gamma_dot)^2 when sheared;
///  - rotational temperature Theta = kappa <|omega - <omega>|^2> / 12 (SPEC §3);
///  - collision rate per particle 2 N_c/(N dt) and the mean free time N dt/(2 N_c);
///  - the stress tensor P = P^k + P^c, P^k = (1/V) sum m c c, P^c = (1/(V dt)) sum r_ij (x) J_j over
///    collisions (J_j the impulse on j, r_ij = x_j - x_i), or the DEM contact virial (1/V) sum r F;
///    reported as P* = P/(rho_p sigma^2 gamma_dot^2) = (pi/6) P_reduced.
/// One value of each per sample interval is appended to a series; compare/ block-averages them.
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "sim/core/observer.hpp"

namespace granular::core::observables {

class BasicObservables final : public Observer {
 public:
  /// @param kappa moment-of-inertia factor (I = kappa m sigma^2/4)
  explicit BasicObservables(double kappa) : kappa_(kappa) {}

  void on_collision(const CollisionRecord& c) override;
  /// Adds the DEM contact virial sum r_ij (x) F_ij for the interval ending at the next sample.
  void set_contact_virial(const Mat3& virial) { contact_virial_ = virial; has_virial_ = true; }
  /// The contact number Z of the next sample (DEM); recorded as series "Z" when finite.
  void set_contact_number(double z) { contact_number_ = z; }
  void on_sample(const Sample& s) override;

  /// Named series: T, T_xx, T_yy, T_zz, T_rot, omega_y, collision_rate, mean_free_time,
  /// P_xx...P_zz, and Z when set_contact_number() gave one.
  [[nodiscard]] const std::map<std::string, std::vector<double>>& series() const { return series_; }
  /// Replace the series and the time of the last sample (restart from a checkpoint written at
  /// a sample time, when the interval accumulators are empty).
  void restore(std::map<std::string, std::vector<double>> s, double last_sample_time) {
    series_ = std::move(s);
    last_time_ = last_sample_time;
  }
  /// Sampled values of the last sample (for progress lines).
  [[nodiscard]] double last(const std::string& name) const;
  /// T* of the last sample, equilibration samples too (progress lines).
  [[nodiscard]] double last_temperature() const { return last_temperature_; }
  /// The accumulators of the interval since the last sample ({last sample time, collisions,
  /// collisional virial (9, row-major)}), for a checkpoint written between two samples.
  [[nodiscard]] std::vector<double> interval_state() const;
  /// Restores interval_state() (throws std::invalid_argument on a wrong size).
  void restore_interval(const std::vector<double>& state);

 private:
  double kappa_;
  Mat3 coll_virial_ = Mat3::Zero();
  Mat3 contact_virial_ = Mat3::Zero();
  bool has_virial_ = false;
  double contact_number_ = std::numeric_limits<double>::quiet_NaN();
  std::int64_t collisions_ = 0;
  double last_time_ = -1.0;
  double last_temperature_ = 0.0;
  std::map<std::string, std::vector<double>> series_;
};

}  // namespace granular::core::observables
