#include "sim/core/observables/basic_observables.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/core/constants.hpp"

namespace granular::core::observables {

void BasicObservables::on_collision(const CollisionRecord& c) {
  if (c.wall >= 0) return;  // grain pairs only: the bulk stress and the pair collision rate
  coll_virial_.noalias() += c.r_ij * c.impulse.transpose();
  ++collisions_;
}

double BasicObservables::last(const std::string& name) const {
  auto it = series_.find(name);
  return (it == series_.end() || it->second.empty()) ? 0.0 : it->second.back();
}

std::vector<double> BasicObservables::interval_state() const {
  std::vector<double> v{last_time_, static_cast<double>(collisions_)};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) v.push_back(coll_virial_(a, b));
  return v;
}

void BasicObservables::restore_interval(const std::vector<double>& v) {
  if (v.size() != 11)
    throw std::invalid_argument("basic observables: interval state of " +
                                std::to_string(v.size()) + " values, expected 11");
  last_time_ = v[0];
  collisions_ = static_cast<std::int64_t>(v[1]);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) coll_virial_(a, b) = v[static_cast<std::size_t>(2 + 3 * a + b)];
}

void BasicObservables::on_sample(const Sample& s) {
  const ParticleState& st = s.state;
  const double dt = s.state.time - last_time_;
  const bool have_interval = last_time_ >= 0.0 && dt > 0.0;
  last_time_ = st.time;
  const auto n = static_cast<double>(st.size());
  const double volume = st.box.length.prod();
  const double gd = st.box.shear_rate;

  // Fluctuations: about the imposed profile gamma_dot z (Lees-Edwards), or between walls about
  // the measured mean velocity of layers one diameter thick (the walls let the grains slip, so
  // the mean profile is not the wall-to-wall line; under gravity it is far from it).
  std::vector<Vec3> layer_mean;
  double layer_origin = 0.0;
  if (st.box.bounded) {
    const double lz = st.box.length[kGradient];
    layer_origin = -0.5 * lz;
    const auto layers = static_cast<std::size_t>(std::max(1.0, std::floor(lz)));
    layer_mean.assign(layers, Vec3::Zero());
    std::vector<double> count(layers, 0.0);
    for (std::size_t i = 0; i < st.size(); ++i) {
      const auto k = std::min(layers - 1, static_cast<std::size_t>(std::max(
                                              0.0, std::floor(st.x[i][kGradient] - layer_origin))));
      layer_mean[k] += st.v[i];
      count[k] += 1.0;
    }
    for (std::size_t k = 0; k < layers; ++k)
      if (count[k] > 0.0) layer_mean[k] /= count[k];
  }
  Mat3 kin = Mat3::Zero();
  Vec3 wsum = Vec3::Zero();
  for (std::size_t i = 0; i < st.size(); ++i) {
    Vec3 c = st.v[i];
    if (!layer_mean.empty()) {
      const auto k = std::min(layer_mean.size() - 1,
                              static_cast<std::size_t>(std::max(
                                  0.0, std::floor(st.x[i][kGradient] - layer_origin))));
      c -= layer_mean[k];
    } else {
      c[kFlow] -= gd * st.x[i][kGradient];
    }
    kin.noalias() += c * c.transpose();
    if (!st.omega.empty()) wsum += st.omega[i];
  }
  last_temperature_ = kin.trace() / (3.0 * n);
  if (!s.production || !have_interval) {
    coll_virial_.setZero();
    collisions_ = 0;
    has_virial_ = false;
    return;
  }
  double rot = 0.0;
  if (!st.omega.empty()) {
    const Vec3 wbar = wsum / n;
    for (const auto& w : st.omega) rot += (w - wbar).squaredNorm();
    rot = kappa_ * rot / (12.0 * n);
  }
  series_["T_xx"].push_back(kin(0, 0) / n);
  series_["T_yy"].push_back(kin(1, 1) / n);
  series_["T_zz"].push_back(kin(2, 2) / n);
  series_["T"].push_back(kin.trace() / (3.0 * n));
  series_["T_rot"].push_back(rot);
  series_["omega_y"].push_back(st.omega.empty() ? 0.0 : wsum[kVorticity] / n);
  series_["collision_rate"].push_back(2.0 * static_cast<double>(collisions_) / (n * dt));
  series_["mean_free_time"].push_back(collisions_ > 0
                                          ? n * dt / (2.0 * static_cast<double>(collisions_))
                                          : kNever);
  Mat3 p = kin / volume;
  if (has_virial_) {
    p += contact_virial_ / volume;
  } else {
    p += coll_virial_ / (volume * dt);
  }
  p *= kPi / 6.0;  // P* = P/(rho_p sigma^2 gamma_dot^2) with rho_p = 6 m/(pi sigma^3)
  static const char* kNames[3][3] = {{"P_xx", "P_xy", "P_xz"}, {"P_yx", "P_yy", "P_yz"},
                                     {"P_zx", "P_zy", "P_zz"}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) series_[kNames[a][b]].push_back(p(a, b));
  if (std::isfinite(contact_number_)) series_["Z"].push_back(contact_number_);
  coll_virial_.setZero();
  collisions_ = 0;
  has_virial_ = false;
  contact_number_ = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace granular::core::observables
