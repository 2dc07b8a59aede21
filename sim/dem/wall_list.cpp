#include "sim/dem/wall_list.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace granular::dem {

WallGeometry WallGeometry::make(const std::vector<core::Wall>& walls, double lx, double ly,
                                const std::array<double, 2>& shift_x) {
  WallGeometry g;
  g.lx = lx;
  g.ly = ly;
  if (walls.empty()) return g;
  g.site_reach = 0.5 * (1.0 + walls.front().diameter);
  for (std::size_t w = 0; w < 2 && w < walls.size(); ++w) {
    Side& s = g.wall[w];
    s.side = walls[w].side;
    s.plane_z = walls[w].plane_z;
    s.velocity_x = walls[w].velocity_x;
    s.shift_x = shift_x[w];
    for (const auto& p : walls[w].sites) {
      s.x.push_back(p[0]);
      s.y.push_back(p[1]);
      s.z.push_back(p[2]);
    }
  }
  return g;
}

namespace {

/// Nearest image shift (in edges) of a separation d along an edge of length l.
int nearest_image(double d, double l) { return -static_cast<int>(std::lround(d / l)); }

/// Appends grain i's backstop entries and hands the wall particles to `sites(w, i)`; then sorts
/// the row by code.
template <class Sites>
WallList build_rows(const double* z, std::size_t n, const WallGeometry& g,
                    const std::array<WallPose, 2>& pose, double skin, Sites&& sites) {
  WallList out;
  out.offsets.assign(n + 1, 0);
  // How far from its plane a wall particle can sit, plus the contact reach and the skin: grains
  // farther from the plane touch nothing of that wall.
  std::array<double, 2> depth{};
  for (int w = 0; w < 2; ++w) {
    const auto& s = g.wall[static_cast<std::size_t>(w)];
    double deepest = 0.0;
    for (const double zs : s.z) deepest = std::max(deepest, s.side * (s.plane_z - zs));
    depth[static_cast<std::size_t>(w)] = deepest + g.site_reach + skin;
  }
  std::vector<std::pair<std::int32_t, std::uint8_t>> row;
  for (std::size_t i = 0; i < n; ++i) {
    row.clear();
    for (int w = 0; w < 2; ++w) {
      const auto& s = g.wall[static_cast<std::size_t>(w)];
      if (s.x.empty()) continue;
      // Distance of the centre from the (displaced) plane.
      const double gap = s.side * (s.plane_z + pose[static_cast<std::size_t>(w)].z - z[i]);
      if (gap >= depth[static_cast<std::size_t>(w)]) continue;
      if (gap < 0.5 + skin) row.emplace_back(wall_code(w, -1), std::uint8_t{4});
      sites(w, i, row);
    }
    std::sort(row.begin(), row.end());
    for (const auto& [c, im] : row) {
      out.code.push_back(c);
      out.image.push_back(im);
    }
    out.offsets[i + 1] = static_cast<std::int64_t>(out.code.size());
  }
  return out;
}

}  // namespace

WallList WallList::reference(const double* x, const double* y, const double* z, std::size_t n,
                             const WallGeometry& g, const std::array<WallPose, 2>& pose,
                             double skin) {
  const double r2max = (g.site_reach + skin) * (g.site_reach + skin);
  return build_rows(z, n, g, pose, skin, [&](int w, std::size_t i, auto& row) {
    const auto& s = g.wall[static_cast<std::size_t>(w)];
    for (std::size_t k = 0; k < s.x.size(); ++k)
      for (int ix = -1; ix <= 1; ++ix)
        for (int iy = -1; iy <= 1; ++iy) {
          const auto wu = static_cast<std::size_t>(w);
          const double dx = g.wrapped_x(wu, k, pose[wu].x) + ix * g.lx - x[i];
          const double dy = s.y[k] + iy * g.ly - y[i];
          const double dz = s.z[k] + pose[wu].z - z[i];
          if (dx * dx + dy * dy + dz * dz < r2max)
            row.emplace_back(wall_code(w, static_cast<std::int32_t>(k)),
                             static_cast<std::uint8_t>((ix + 1) + 3 * (iy + 1)));
        }
  });
}

WallList WallList::build(const double* x, const double* y, const double* z, std::size_t n,
                         const WallGeometry& g, const std::array<WallPose, 2>& pose,
                         double skin) {
  const double reach = g.site_reach + skin;
  const double r2max = reach * reach;
  // Cells of the wall particles in x and y, at least `reach` wide; with fewer than 3 per edge
  // every wall particle of that wall is a candidate (small faces).
  const int ncx = std::max(1, static_cast<int>(std::floor(g.lx / reach)));
  const int ncy = std::max(1, static_cast<int>(std::floor(g.ly / reach)));
  const bool grid = ncx >= 3 && ncy >= 3;
  if (!grid) return reference(x, y, z, n, g, pose, skin);
  const double wx = g.lx / ncx, wy = g.ly / ncy;
  auto cell_of = [&](double px, double py, int& cx, int& cy) {
    cx = std::clamp(static_cast<int>(std::floor((px + 0.5 * g.lx) / wx)), 0, ncx - 1);
    cy = std::clamp(static_cast<int>(std::floor((py + 0.5 * g.ly) / wy)), 0, ncy - 1);
  };
  // Per wall: the wall particles' positions at t, wrapped into the box, bucketed by cell.
  struct Grid {
    std::vector<std::int32_t> start, index;
    std::vector<double> px;  // wrapped x at t
  };
  std::array<Grid, 2> grids;
  for (std::size_t w = 0; w < 2; ++w) {
    const auto& s = g.wall[w];
    Grid& gr = grids[w];
    gr.px.resize(s.x.size());
    std::vector<std::int32_t> cell(s.x.size());
    gr.start.assign(static_cast<std::size_t>(ncx * ncy) + 1, 0);
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      const double px = g.wrapped_x(w, k, pose[w].x);
      gr.px[k] = px;
      int cx = 0, cy = 0;
      cell_of(px, s.y[k], cx, cy);
      cell[k] = cx + ncx * cy;
      ++gr.start[static_cast<std::size_t>(cell[k]) + 1];
    }
    for (std::size_t c = 0; c + 1 < gr.start.size(); ++c) gr.start[c + 1] += gr.start[c];
    gr.index.resize(s.x.size());
    std::vector<std::int32_t> fill(gr.start.begin(), gr.start.end() - 1);
    for (std::size_t k = 0; k < s.x.size(); ++k)
      gr.index[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell[k])]++)] =
          static_cast<std::int32_t>(k);
  }
  return build_rows(z, n, g, pose, skin, [&](int w, std::size_t i, auto& row) {
    const auto& s = g.wall[static_cast<std::size_t>(w)];
    const Grid& gr = grids[static_cast<std::size_t>(w)];
    int cx = 0, cy = 0;
    cell_of(x[i], y[i], cx, cy);
    for (int oy = -1; oy <= 1; ++oy)
      for (int ox = -1; ox <= 1; ++ox) {
        const int c = (cx + ox + ncx) % ncx + ncx * ((cy + oy + ncy) % ncy);
        for (auto q = gr.start[static_cast<std::size_t>(c)];
             q < gr.start[static_cast<std::size_t>(c) + 1]; ++q) {
          const auto k = static_cast<std::size_t>(gr.index[static_cast<std::size_t>(q)]);
          double dx = gr.px[k] - x[i];
          double dy = s.y[k] - y[i];
          const int ix = nearest_image(dx, g.lx), iy = nearest_image(dy, g.ly);
          dx += ix * g.lx;
          dy += iy * g.ly;
          const double dz = s.z[k] + pose[static_cast<std::size_t>(w)].z - z[i];
          if (dx * dx + dy * dy + dz * dz < r2max)
            row.emplace_back(wall_code(w, static_cast<std::int32_t>(k)),
                             static_cast<std::uint8_t>((ix + 1) + 3 * (iy + 1)));
        }
      }
  });
}

}  // namespace granular::dem
