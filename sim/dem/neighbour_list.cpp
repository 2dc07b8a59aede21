#include "sim/dem/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/core/error.hpp"

namespace granular::dem {

ImageShifts ImageShifts::make(const LeBox& box) {
  ImageShifts s;
  for (int iz = -1; iz <= 1; ++iz)
    for (int iy = -1; iy <= 1; ++iy)
      for (int ix = -1; ix <= 1; ++ix) {
        const int c = (ix + 1) + 3 * (iy + 1) + 9 * (iz + 1);
        s.x[c] = ix * box.length[0] + iz * box.offset;
        s.y[c] = iy * box.length[1];
        s.z[c] = iz * box.length[2];
        s.vx[c] = iz * box.shear_rate * box.length[2];
      }
  return s;
}

int minimum_image_code(double dx, double dy, double dz, const LeBox& box) {
  const int iz = -static_cast<int>(std::lround(dz / box.length[2]));
  dx += iz * box.offset;
  const int ix = -static_cast<int>(std::lround(dx / box.length[0]));
  const int iy = -static_cast<int>(std::lround(dy / box.length[1]));
  return (std::clamp(ix, -1, 1) + 1) + 3 * (std::clamp(iy, -1, 1) + 1) +
         9 * (std::clamp(iz, -1, 1) + 1);
}

void check_box(const LeBox& box, double r_list) {
  for (int d = 0; d < 3; ++d)
    if (!(box.length[d] > 2.0 * r_list))
      throw core::SceneError("particles.count", "box edge " + std::to_string(box.length[d]),
                             "every box edge must exceed 2 (sigma + skin) = " +
                                 std::to_string(2.0 * r_list) + " sigma for the DEM engine");
}

namespace {

void sort_rows(NeighbourList& nl) {
  // Sort each row by partner index (deterministic order, and history transfer by merging).
  std::vector<std::pair<std::int32_t, std::uint8_t>> row;
  for (std::size_t i = 0; i + 1 < nl.offsets.size(); ++i) {
    const auto a = nl.offsets[i], b = nl.offsets[i + 1];
    row.clear();
    for (auto p = a; p < b; ++p) row.emplace_back(nl.partner[p], nl.image[p]);
    std::sort(row.begin(), row.end());
    for (auto p = a; p < b; ++p) {
      nl.partner[p] = row[p - a].first;
      nl.image[p] = row[p - a].second;
    }
  }
}

}  // namespace

NeighbourList NeighbourList::reference(const double* x, const double* y, const double* z,
                                       std::size_t n, const LeBox& box, double r_list) {
  NeighbourList nl;
  nl.r_list = r_list;
  nl.offsets.assign(n + 1, 0);
  const ImageShifts s = ImageShifts::make(box);
  const double r2max = r_list * r_list;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
      const int c = minimum_image_code(dx, dy, dz, box);
      const double ex = dx + s.x[c], ey = dy + s.y[c], ez = dz + s.z[c];
      if (ex * ex + ey * ey + ez * ez < r2max) {
        nl.partner.push_back(static_cast<std::int32_t>(j));
        nl.image.push_back(static_cast<std::uint8_t>(c));
      }
    }
    nl.offsets[i + 1] = static_cast<std::int64_t>(nl.partner.size());
  }
  return nl;
}

NeighbourList NeighbourList::build(const double* x, const double* y, const double* z,
                                   std::size_t n, const LeBox& box, double r_list) {
  std::array<int, 3> nc{};
  std::array<double, 3> w{};
  for (int d = 0; d < 3; ++d) {
    nc[d] = static_cast<int>(std::floor(box.length[d] / r_list));
    if (nc[d] < 3) return reference(x, y, z, n, box, r_list);
    w[d] = box.length[d] / nc[d];
  }
  auto cell_of = [&](double v, int d) {
    int c = static_cast<int>(std::floor((v + 0.5 * box.length[d]) / w[d]));
    c %= nc[d];
    if (c < 0) c += nc[d];
    return c;
  };
  const std::size_t ncell = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];
  std::vector<std::int32_t> head(ncell + 1, 0), cell(n), sorted(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cell_of(x[i], 0) + nc[0] * (cell_of(y[i], 1) + nc[1] * cell_of(z[i], 2));
    cell[i] = c;
    ++head[c + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) head[c + 1] += head[c];
  {
    std::vector<std::int32_t> fill(head.begin(), head.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted[fill[cell[i]]++] = static_cast<std::int32_t>(i);
  }

  NeighbourList nl;
  nl.r_list = r_list;
  nl.offsets.assign(n + 1, 0);
  nl.partner.reserve(n * 8);
  nl.image.reserve(n * 8);
  const ImageShifts s = ImageShifts::make(box);
  const double r2max = r_list * r_list;
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cell[i];
    const int cx = c % nc[0], cy = (c / nc[0]) % nc[1], cz = c / (nc[0] * nc[1]);
    for (int dz = -1; dz <= 1; ++dz) {
      const int zz = cz + dz;
      const int iz = zz < 0 ? -1 : (zz >= nc[2] ? 1 : 0);  // image of j across z
      const int wz = (zz + nc[2]) % nc[2];
      // x cells of j's layer: those under x_i, shifted by the LE offset when crossing z.
      int x0 = cx - 1;
      if (iz != 0) {
        // The image of a j in column cj sits at x_j + iz d: search x_j near x_i - iz d.
        x0 = cell_of(x[i] - iz * box.offset, 0) - 1;
      }
      for (int dy = -1; dy <= 1; ++dy) {
        const int wy = (cy + dy + nc[1]) % nc[1];
        for (int k = 0; k < 3; ++k) {
          const int wx = ((x0 + k) % nc[0] + nc[0]) % nc[0];
          const int cc = wx + nc[0] * (wy + nc[1] * wz);
          for (int q = head[cc]; q < head[cc + 1]; ++q) {
            const auto j = static_cast<std::size_t>(sorted[q]);
            if (j <= i) continue;
            const double dx = x[j] - x[i], dyv = y[j] - y[i], dzv = z[j] - z[i];
            const int code = minimum_image_code(dx, dyv, dzv, box);
            const double ex = dx + s.x[code], ey = dyv + s.y[code], ez = dzv + s.z[code];
            if (ex * ex + ey * ey + ez * ez < r2max) {
              nl.partner.push_back(static_cast<std::int32_t>(j));
              nl.image.push_back(static_cast<std::uint8_t>(code));
            }
          }
        }
      }
    }
    nl.offsets[i + 1] = static_cast<std::int64_t>(nl.partner.size());
  }
  sort_rows(nl);
  return nl;
}

}  // namespace granular::dem
