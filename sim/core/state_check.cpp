/// @file state_check.cpp
#include "sim/core/state_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/core/error.hpp"

namespace granular::core {
namespace {

constexpr std::array<const char*, 3> kAxisNames = {"x", "y", "z"};
constexpr std::array<const char*, 3> kEdgeNames = {"Lx", "Ly", "Lz"};

std::string vec_text(const Vec3& v) {
  std::string text = "(";
  for (int d = 0; d < 3; ++d) {
    text += format_value(v[d]);
    text += d < 2 ? ", " : ")";
  }
  return text;
}

[[noreturn]] void reject(const std::string& what) {
  throw SimulationError("invalid particle state: " + what);
}

void require_finite(double value, const std::string& name) {
  if (!std::isfinite(value)) reject(name + " = " + format_value(value) + " is not finite");
}

void require_finite(const std::vector<Vec3>& values, const char* name) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!values[i].allFinite()) {
      reject("particle " + std::to_string(i) + ": " + name + " = " + vec_text(values[i]) +
             " is not finite");
    }
  }
}

void require_length(std::size_t got, std::size_t n, const char* name, bool may_be_empty) {
  if (got == n || (may_be_empty && got == 0)) return;
  reject(std::string(name) + " has " + std::to_string(got) + " entries for " + std::to_string(n) +
         " particles");
}

/// Cell list over the primary cell with cells at least one diameter wide, so that every sphere
/// overlapping sphere i lies in the 3x3x3 cells around i (around i's x shifted by the LE offset
/// for the layers across z = +-Lz/2).
class CellList {
 public:
  CellList(const ParticleState& s, double diameter) : box_(s.box) {
    for (int d = 0; d < 3; ++d) {
      const double n = std::floor(box_.length[d] / diameter);
      // At most ~N cells in all: a dilute state must not allocate a huge empty grid.
      nc_[d] = static_cast<std::int64_t>(
          std::clamp(n, 1.0, std::max(1.0, std::cbrt(static_cast<double>(s.size())) + 1.0)));
      width_[d] = box_.length[d] / static_cast<double>(nc_[d]);
    }
    head_.assign(static_cast<std::size_t>(nc_[0] * nc_[1] * nc_[2]), -1);
    next_.assign(s.size(), -1);
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto c = static_cast<std::size_t>(index(cell(s.x[i])));
      next_[i] = head_[c];
      head_[c] = static_cast<std::int64_t>(i);
    }
  }

  /// Indices of the (distinct) cells that can hold a sphere overlapping one at `x`.
  [[nodiscard]] std::vector<std::int64_t> neighbourhood(const Vec3& x) const {
    std::vector<std::int64_t> cells;
    cells.reserve(27);
    const std::array<std::int64_t, 3> home = cell(x);
    for (std::int64_t dz = -1; dz <= 1; ++dz) {
      std::int64_t cz = home[2] + dz;
      std::array<std::int64_t, 3> centre = home;
      if (cz < 0 || cz >= nc_[2]) {
        // The image of a partner across the top face sits at x_j + le_offset (and at
        // x_j - le_offset across the bottom face), so its cell is found from x -/+ le_offset.
        const double shift = cz < 0 ? -box_.le_offset : box_.le_offset;
        centre = cell(Vec3(x[0] - shift, x[1], x[2]));
        cz = (cz + nc_[2]) % nc_[2];
      }
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const std::int64_t cx = ((centre[0] + dx) % nc_[0] + nc_[0]) % nc_[0];
          const std::int64_t cy = ((centre[1] + dy) % nc_[1] + nc_[1]) % nc_[1];
          cells.push_back(index({cx, cy, cz}));
        }
      }
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    return cells;
  }

  [[nodiscard]] std::int64_t first(std::int64_t c) const {
    return head_[static_cast<std::size_t>(c)];
  }
  [[nodiscard]] std::int64_t next(std::int64_t i) const {
    return next_[static_cast<std::size_t>(i)];
  }

 private:
  [[nodiscard]] std::array<std::int64_t, 3> cell(const Vec3& x) const {
    std::array<std::int64_t, 3> c{};
    for (int d = 0; d < 3; ++d) {
      double u = x[d] + 0.5 * box_.length[d];
      u -= box_.length[d] * std::floor(u / box_.length[d]);  // wraps shifted positions
      c[static_cast<std::size_t>(d)] =
          std::clamp<std::int64_t>(static_cast<std::int64_t>(u / width_[d]), 0, nc_[d] - 1);
    }
    return c;
  }
  [[nodiscard]] std::int64_t index(const std::array<std::int64_t, 3>& c) const {
    return (c[2] * nc_[1] + c[1]) * nc_[0] + c[0];
  }

  Box box_;
  std::array<std::int64_t, 3> nc_{};
  Vec3 width_ = Vec3::Ones();
  std::vector<std::int64_t> head_;
  std::vector<std::int64_t> next_;
};

/// Lees-Edwards minimum image of r_i - r_j (the convention of the engines: the z wrap first,
/// with its x shift by the LE offset, then x and y).
Vec3 minimum_image(Vec3 dr, const Box& box) {
  const Vec3& L = box.length;
  const double shifts = box.bounded ? 0.0 : std::round(dr[2] / L[2]);  // walls: z not periodic
  dr[2] -= shifts * L[2];
  dr[0] -= shifts * box.le_offset;
  dr[0] -= L[0] * std::round(dr[0] / L[0]);
  dr[1] -= L[1] * std::round(dr[1] / L[1]);
  return dr;
}

void check_overlaps(const ParticleState& s, const StateCheckOptions& opt) {
  const CellList cells(s, opt.diameter);
  const double contact = opt.diameter * (1.0 - opt.overlap_tolerance);
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (const std::int64_t c : cells.neighbourhood(s.x[i])) {
      for (std::int64_t j = cells.first(c); j >= 0; j = cells.next(j)) {
        const auto uj = static_cast<std::size_t>(j);
        if (uj <= i) continue;  // each pair once
        const double r = minimum_image(s.x[i] - s.x[uj], s.box).norm();
        if (r < contact) {
          reject("particles " + std::to_string(i) + " and " + std::to_string(uj) +
                 " overlap: centre distance " + format_value(r) + " < diameter " +
                 format_value(opt.diameter) + " (overlap " + format_value(opt.diameter - r) +
                 ", tolerance " + format_value(opt.overlap_tolerance * opt.diameter) +
                 "); positions " + vec_text(s.x[i]) + " and " + vec_text(s.x[uj]));
        }
      }
    }
  }
}

}  // namespace

void check_state(const ParticleState& s, const StateCheckOptions& opt) {
  if (opt.species_count < 1) throw std::invalid_argument("check_state: species_count must be >= 1");
  if (!(opt.diameter > 0.0) || !(opt.overlap_tolerance >= 0.0) ||
      !(opt.position_tolerance >= 0.0)) {
    throw std::invalid_argument("check_state: diameter must be > 0, tolerances finite and >= 0");
  }
  const std::size_t n = s.size();
  require_length(s.v.size(), n, "v", false);
  require_length(s.image.size(), n, "image", false);
  require_length(s.species.size(), n, "species", false);
  require_length(s.omega.size(), n, "omega", true);
  require_length(s.le_shift_x.size(), n, "le_shift_x", true);

  require_finite(s.time, "time");
  require_finite(s.box.shear_rate, "shear rate");
  require_finite(s.box.le_offset, "Lees-Edwards offset");
  require_finite(s.box.wall_shift_x[0], "bottom wall shift");
  require_finite(s.box.wall_shift_x[1], "top wall shift");
  for (int d = 0; d < 3; ++d) {
    const std::string name = std::string("box edge ") + kEdgeNames[static_cast<std::size_t>(d)];
    require_finite(s.box.length[d], name);
    if (!(s.box.length[d] > 0.0)) reject(name + " = " + format_value(s.box.length[d]) + " <= 0");
  }
  const double lx = s.box.length[0];
  if (s.box.le_offset < -opt.position_tolerance * lx ||
      s.box.le_offset > lx * (1.0 + opt.position_tolerance)) {
    reject("Lees-Edwards offset " + format_value(s.box.le_offset) +
           " outside [0, Lx = " + format_value(lx) + "]");
  }

  require_finite(s.x, "position");
  require_finite(s.v, "velocity");
  require_finite(s.omega, "spin");
  for (std::size_t i = 0; i < s.le_shift_x.size(); ++i) {
    require_finite(s.le_shift_x[i], "particle " + std::to_string(i) + ": le_shift_x");
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      const double half = 0.5 * s.box.length[d];
      const double slack = opt.position_tolerance * s.box.length[d];
      if (s.x[i][d] < -half - slack || s.x[i][d] > half + slack) {
        reject("particle " + std::to_string(i) + ": position " + vec_text(s.x[i]) +
               " outside the box along " + kAxisNames[static_cast<std::size_t>(d)] +
               " ([-L/2, L/2) with L = " + format_value(s.box.length[d]) + ")");
      }
    }
    if (s.species[i] >= opt.species_count) {
      reject("particle " + std::to_string(i) + ": species index " +
             std::to_string(static_cast<int>(s.species[i])) + " out of range (the scene has " +
             std::to_string(opt.species_count) + " species)");
    }
  }
  if (opt.hard_spheres) check_overlaps(s, opt);
}

}  // namespace granular::core
