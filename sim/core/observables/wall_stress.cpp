#include "sim/core/observables/wall_stress.hpp"

#include <cmath>
#include <stdexcept>

#include "sim/core/constants.hpp"

namespace granular::core::observables {
namespace {
constexpr const char* kWall[2] = {"bottom", "top"};
constexpr const char* kAxis[3] = {"x", "y", "z"};
}  // namespace

WallStress::WallStress(double bin, double area, double start)
    : bin_(bin), area_(area), start_(start) {
  if (!(bin > 0.0) || !(area > 0.0))
    throw std::invalid_argument("wall stress: bin and area must be > 0");
  series_["t"];
  for (const char* w : kWall) {
    for (const char* a : kAxis) series_[std::string("P_") + a + "z_" + w];
    series_[std::string("collisions_") + w];
  }
  series_["power_in"];
  series_["dissipation"];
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
  return v;
}

void WallStress::restore(std::map<std::string, std::vector<double>> series,
                         const std::vector<double>& open) {
  if (open.size() != 11)
    throw std::invalid_argument("wall stress: open-bin state of " + std::to_string(open.size()) +
                                " values, expected 11");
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
}

}  // namespace granular::core::observables
