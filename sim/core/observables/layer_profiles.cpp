#include "sim/core/observables/layer_profiles.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/core/constants.hpp"

namespace granular::core::observables {

namespace {

// Quantity slots of the packed averager; each has grid.count components.
enum Slot : std::size_t {
  kPhi = 0,
  kCount = 1,
  kVel = 2,   // 3 slots
  kTemp = 5,  // 3 slots
  kTempMean = 8,
  kSpin = 9,    // 3 slots
  kTheta = 12,  // 3 slots
  kThetaMean = 15,
  kSlots = 16,
};

double cap_volume_below(double u, double radius) {
  const double c = std::clamp(u, -radius, radius);
  return kPi * (radius + c) * (radius + c) * (2.0 * radius - c) / 3.0;
}

}  // namespace

double sphere_slab_volume(double zc, double radius, double a, double b) {
  return cap_volume_below(b - zc, radius) - cap_volume_below(a - zc, radius);
}

LayerSnapshot layer_snapshot(const LayerGrid& grid, std::span<const Vec3> x,
                             std::span<const Vec3> v, std::span<const Vec3> omega, double area,
                             double diameter, double affine_shear_rate) {
  grid.check();
  if (v.size() != x.size()) throw std::invalid_argument("layer_snapshot: x and v differ in size");
  const bool spins = !omega.empty();
  if (spins && omega.size() != x.size()) {
    throw std::invalid_argument("layer_snapshot: omega has the wrong size");
  }
  if (!(area > 0.0) || !(diameter > 0.0)) {
    throw std::invalid_argument("layer_snapshot: area and diameter must be > 0");
  }
  const std::size_t n_layers = grid.count;
  const double w = grid.width();
  const double radius = 0.5 * diameter;
  const auto n_cells = static_cast<long>(n_layers);

  LayerSnapshot s;
  s.solid_fraction.assign(n_layers, 0.0);
  s.count.assign(n_layers, 0);
  s.mean_velocity.assign(n_layers, Vec3::Zero());
  s.velocity_m2.assign(n_layers, Vec3::Zero());
  s.mean_spin.assign(n_layers, Vec3::Zero());
  s.spin_m2.assign(n_layers, Vec3::Zero());
  s.mean_relative.assign(n_layers, Vec3::Zero());
  std::vector<Vec3>& mean_c = s.mean_relative;

  // Pass 1: sliced volume, counts, means.
  std::vector<long> layer_of(x.size(), -1);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double z = x[i][kGradient];
    // Sliced volume over every layer the sphere touches (images across a periodic z).
    const double u_lo = (z - radius - grid.z_lo) / w;
    const double u_hi = (z + radius - grid.z_lo) / w;
    for (auto k = static_cast<long>(std::floor(u_lo)); k <= static_cast<long>(std::floor(u_hi));
         ++k) {
      long l = k;
      if (grid.periodic) {
        l = ((k % n_cells) + n_cells) % n_cells;
      } else if (k < 0 || k >= n_cells) {
        continue;
      }
      const double a = grid.z_lo + static_cast<double>(k) * w;
      s.solid_fraction[static_cast<std::size_t>(l)] += sphere_slab_volume(z, radius, a, a + w);
    }
    // For a periodic grid, wrapped z may sit slightly outside [z_lo, z_hi): the sphere images
    // are then handled by the k loop above because z itself is used unfolded.
    const auto idx = grid.index(z);
    if (!idx) continue;
    const std::size_t l = *idx;
    layer_of[i] = static_cast<long>(l);
    ++s.count[l];
    s.mean_velocity[l] += v[i];
    Vec3 c = v[i];
    c[kFlow] -= affine_shear_rate * z;
    mean_c[l] += c;
    if (spins) s.mean_spin[l] += omega[i];
  }
  for (std::size_t l = 0; l < n_layers; ++l) {
    s.solid_fraction[l] /= area * w;
    if (s.count[l] == 0) continue;
    const double inv = 1.0 / static_cast<double>(s.count[l]);
    s.mean_velocity[l] *= inv;
    mean_c[l] *= inv;
    s.mean_spin[l] *= inv;
  }
  // Pass 2: second moments about the layer means (two-pass for accuracy).
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (layer_of[i] < 0) continue;
    const auto l = static_cast<std::size_t>(layer_of[i]);
    Vec3 c = v[i];
    c[kFlow] -= affine_shear_rate * x[i][kGradient];
    s.velocity_m2[l] += (c - mean_c[l]).cwiseAbs2();
    if (spins) s.spin_m2[l] += (omega[i] - s.mean_spin[l]).cwiseAbs2();
  }
  return s;
}

LayerProfileObserver::LayerProfileObserver(LayerProfileOptions options)
    : options_(options), averager_(kSlots * options.grid.count, options.block_count) {
  options_.grid.check();
  values_.assign(kSlots * options_.grid.count, 0.0);
  weights_.assign(kSlots * options_.grid.count, 0.0);
}

void LayerProfileObserver::on_sample(const Sample& s) {
  if (options_.production_only && !s.production) return;
  add(s.state);
}

void LayerProfileObserver::add(const ParticleState& state) {
  const double area = state.box.length[kFlow] * state.box.length[kVorticity];
  const LayerSnapshot snap = layer_snapshot(options_.grid, state.x, state.v, state.omega, area,
                                            options_.diameter, options_.affine_shear_rate);
  const std::size_t n_layers = options_.grid.count;
  const bool spins = !state.omega.empty();
  const double d2 = options_.diameter * options_.diameter;
  auto put = [&](std::size_t slot, std::size_t l, double value, double weight) {
    values_[slot * n_layers + l] = weight > 0.0 ? value : 0.0;
    weights_[slot * n_layers + l] = weight;
  };
  for (std::size_t l = 0; l < n_layers; ++l) {
    const auto n = static_cast<double>(snap.count[l]);
    put(kPhi, l, snap.solid_fraction[l], 1.0);
    put(kCount, l, n, 1.0);
    const double dof = n > 1.0 ? n - 1.0 : 0.0;
    for (int a = 0; a < 3; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      put(kVel + ua, l, snap.mean_velocity[l][a], n);
      put(kTemp + ua, l, dof > 0.0 ? snap.velocity_m2[l][a] / dof : 0.0, dof);
      put(kSpin + ua, l, snap.mean_spin[l][a], spins ? n : 0.0);
      put(kTheta + ua, l, dof > 0.0 ? 0.25 * options_.kappa * d2 * snap.spin_m2[l][a] / dof : 0.0,
          spins ? dof : 0.0);
    }
    put(kTempMean, l, dof > 0.0 ? snap.velocity_m2[l].sum() / (3.0 * dof) : 0.0, dof);
    put(kThetaMean, l, dof > 0.0 ? options_.kappa * d2 * snap.spin_m2[l].sum() / (12.0 * dof) : 0.0,
        spins ? dof : 0.0);
  }
  averager_.add(values_, weights_);
}

LayerProfile LayerProfileObserver::result() const {
  const std::size_t n_layers = options_.grid.count;
  LayerProfile p;
  p.grid = options_.grid;
  p.samples = averager_.samples();
  p.blocks = averager_.complete_blocks();
  p.z.resize(n_layers);
  for (std::size_t l = 0; l < n_layers; ++l) p.z[l] = options_.grid.centre(l);
  auto column = [&](std::size_t slot) {
    std::vector<Estimate> out(n_layers);
    for (std::size_t l = 0; l < n_layers; ++l) out[l] = averager_.estimate(slot * n_layers + l);
    return out;
  };
  p.solid_fraction = column(kPhi);
  p.count = column(kCount);
  for (std::size_t a = 0; a < 3; ++a) {
    p.velocity[a] = column(kVel + a);
    p.temperature[a] = column(kTemp + a);
    p.spin[a] = column(kSpin + a);
    p.rotational_temperature[a] = column(kTheta + a);
  }
  p.temperature_mean = column(kTempMean);
  p.rotational_temperature_mean = column(kThetaMean);
  return p;
}

}  // namespace granular::core::observables
