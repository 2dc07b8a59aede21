#include "sim/core/observables/wall_stress.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/core/constants.hpp"

namespace granular::core::observables {
namespace {
constexpr const char* kWall[2] = {"bottom", "top"};
constexpr const char* kAxis[3] = {"x", "y", "z"};
}  // namespace

namespace {
constexpr const char* kDrive[5] = {"top_x", "top_z", "top_vx", "top_vz", "spring_star"};
}  // namespace

WallStress::WallStress(double bin, double area, double start, bool driven)
    : bin_(bin), area_(area), start_(start), driven_(driven) {
  if (!(bin > 0.0) || !(area > 0.0))
    throw std::invalid_argument("wall stress: bin and area must be > 0");
  series_["t"];
  for (const char* w : kWall) {
    for (const char* a : kAxis) series_[std::string("P_") + a + "z_" + w];
    series_[std::string("collisions_") + w];
  }
  series_["power_in"];
  series_["dissipation"];
  if (driven_)
    for (const char* k : kDrive) series_[k];
}

void WallStress::on_collision(const CollisionRecord& c) {
  if (c.t < start_) return;
  close_bins_until(c.t);
  dissipated_ += c.energy_loss;
  if (c.wall < 0) return;
  const auto w = static_cast<std::size_t>(c.wall);
  impulse_[w] += c.impulse;
  count_[w] += 1.0;
  power_in_ += -c.impulse.dot(c.wall_velocity);  // impulse on the grain times the wall velocity
}

void WallStress::on_wall_impulse(const WallImpulse& c) {
  if (c.t < start_) return;
  close_bins_until(c.t);
  const auto w = static_cast<std::size_t>(c.wall);
  impulse_[w] += c.impulse;
  count_[w] += static_cast<double>(c.new_contacts);
  power_in_ += -c.impulse.dot(c.wall_velocity);
  if (driven_ && c.driven) {
    const double v[5] = {c.position[0], c.position[2], c.wall_velocity[0], c.wall_velocity[2],
                         c.spring_force};
    for (std::size_t k = 0; k < 5; ++k) drive_[k] += c.dt * v[k];
    drive_[5] += c.dt;
  }
}

void WallStress::close_bins_until(double t) {
  while (start_ + static_cast<double>(index_ + 1) * bin_ <= t) close_bin();
}

void WallStress::close_bin() {
  const double scale = kPi / (6.0 * bin_ * area_);
  series_["t"].push_back(start_ + (static_cast<double>(index_) + 0.5) * bin_);
  for (std::size_t w = 0; w < 2; ++w) {
    const double side = w == 0 ? -1.0 : 1.0;
    for (int a = 0; a < 3; ++a)
      series_[std::string("P_") + kAxis[a] + "z_" + kWall[w]].push_back(side * impulse_[w][a] *
                                                                        scale);
    series_[std::string("collisions_") + kWall[w]].push_back(count_[w]);
    impulse_[w] = Vec3::Zero();
    count_[w] = 0.0;
  }
  series_["power_in"].push_back(power_in_ / bin_);
  series_["dissipation"].push_back(dissipated_ / bin_);
  power_in_ = dissipated_ = 0.0;
  if (driven_) {
    const double span = drive_[5] > 0.0 ? drive_[5] : std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < 5; ++k)
      series_[kDrive[k]].push_back(drive_[k] / span * (k == 4 ? kPi / (6.0 * area_) : 1.0));
    drive_.fill(0.0);
  }
  ++index_;
}

std::vector<double> WallStress::open_bin_state() const {
  std::vector<double> v{static_cast<double>(index_)};
  for (std::size_t w = 0; w < 2; ++w) {
    for (int a = 0; a < 3; ++a) v.push_back(impulse_[w][a]);
    v.push_back(count_[w]);
  }
  v.push_back(power_in_);
  v.push_back(dissipated_);
  if (driven_) v.insert(v.end(), drive_.begin(), drive_.end());
  return v;
}

void WallStress::restore(std::map<std::string, std::vector<double>> series,
                         const std::vector<double>& open) {
  const std::size_t want = driven_ ? 17 : 11;
  if (open.size() != want)
    throw std::invalid_argument("wall stress: open-bin state of " + std::to_string(open.size()) +
                                " values, expected " + std::to_string(want));
  for (const auto& [k, v] : series_)
    if (series.count(k) == 0) throw std::invalid_argument("wall stress: series " + k + " missing");
  series_ = std::move(series);
  index_ = static_cast<std::int64_t>(open[0]);
  for (std::size_t w = 0; w < 2; ++w) {
    for (int a = 0; a < 3; ++a) impulse_[w][a] = open[1 + 4 * w + static_cast<std::size_t>(a)];
    count_[w] = open[4 + 4 * w];
  }
  power_in_ = open[9];
  dissipated_ = open[10];
  if (driven_) std::copy(open.begin() + 11, open.end(), drive_.begin());
}

}  // namespace granular::core::observables
