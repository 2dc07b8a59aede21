// Halo of a brick decomposition of the DEM engine, counted on the engine's own neighbour list of
// a sheared packing (sim/dem/DESIGN-MPI.md, "Measured halo"). No MPI: it counts what each rank
// would have to receive.
//
// The state is the pre-sheared steady state of the DEM benchmark (benchmarks/dem_bench_state:
// 10,187 Hertz-Mindlin beads, phi = 0.586, strain 1.6, about 3.2 contacts per bead), tiled
// k x k x k times for larger N. Tiling keeps the Lees-Edwards images exact: tile layer c is shifted
// along x by c times the state's offset d, and the big box has the offset k d.
//
// For P = px py pz orthogonal bricks (the split with the least surface), two counts per rank:
//   list:   the particles of other bricks that are neighbour-list partners (r_list = 1.3 sigma, the
//           engine's sigma + skin, built by dem::NeighbourList::build, image codes and all) of a
//           particle of this brick: the ghosts the force loop reads;
//   shell:  the particles of other bricks within r_list of this brick (LAMMPS's ghost shell;
//           across the sheared z faces the brick's x extent is taken as unshifted).
// and the messages: the number of other bricks that send a rank list ghosts (direct exchange;
// LAMMPS's staged exchange sends 6 whatever the count).
//
// Usage: halo_count STATE_FILE [--tiles 1,2,5] [--ranks 2,4,8,...]
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "benchmarks/dem_bench_state.hpp"
#include "sim/dem/neighbour_list.hpp"

namespace {

using granular::dem::LeBox;
using granular::dem::NeighbourList;

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> v;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) v.push_back(std::atoi(item.c_str()));
  return v;
}

std::array<int, 3> split(int p) {  // least surface of a cube cut into px py pz bricks
  std::array<int, 3> best{p, 1, 1};
  int best_surface = p + 2;
  for (int px = 1; px <= p; ++px)
    for (int py = 1; px * py <= p; ++py)
      if (p % (px * py) == 0 && px + py + p / (px * py) < best_surface) {
        best = {px, py, p / (px * py)};
        best_surface = px + py + p / (px * py);
      }
  return best;
}

double wrap(double x, double l) { return x - l * std::floor(x / l + 0.5); }

struct Tiled {
  std::vector<double> x, y, z;
  LeBox box;
};

Tiled tile(const granular::core::ParticleState& s, int k) {
  Tiled t;
  const auto& L = s.box.length;
  t.box.length = {k * L[0], k * L[1], k * L[2]};
  t.box.shear_rate = 1.0;
  t.box.offset = wrap(k * s.box.le_offset, t.box.length[0]);
  const double mid = 0.5 * (k - 1);
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      for (int c = 0; c < k; ++c)
        for (std::size_t i = 0; i < s.size(); ++i) {
          t.x.push_back(wrap(s.x[i][0] + (a - mid) * L[0] + c * s.box.le_offset, t.box.length[0]));
          t.y.push_back(wrap(s.x[i][1] + (b - mid) * L[1], t.box.length[1]));
          t.z.push_back(s.x[i][2] + (c - mid) * L[2]);
        }
  return t;
}

struct Counts {
  double list_mean = 0, list_max = 0, shell_mean = 0, shell_max = 0, msg_mean = 0, msg_max = 0;
};

Counts count(const Tiled& t, const NeighbourList& nl, int p) {
  const std::array<int, 3> d = split(p);
  const std::size_t n = t.x.size();
  std::array<double, 3> lb;
  for (int a = 0; a < 3; ++a) lb[a] = t.box.length[a] / d[a];
  auto cell = [&](double v, int a) {
    int c = static_cast<int>(std::floor((v + 0.5 * t.box.length[a]) / lb[a]));
    return ((c % d[a]) + d[a]) % d[a];
  };
  std::vector<std::int32_t> owner(n);
  std::vector<std::array<int, 3>> bc(n);
  for (std::size_t i = 0; i < n; ++i) {
    bc[i] = {cell(t.x[i], 0), cell(t.y[i], 1), cell(t.z[i], 2)};
    owner[i] = bc[i][0] + d[0] * (bc[i][1] + d[1] * bc[i][2]);
  }
  // list ghosts: (brick, particle) of a cross-brick pair, both ways; messages: (brick, source)
  std::vector<std::uint64_t> ghost, msg;
  for (std::size_t i = 0; i < n; ++i)
    for (std::int64_t q = nl.offsets[i]; q < nl.offsets[i + 1]; ++q) {
      const std::size_t j = static_cast<std::size_t>(nl.partner[static_cast<std::size_t>(q)]);
      if (owner[i] == owner[j]) continue;
      ghost.push_back(static_cast<std::uint64_t>(owner[i]) * n + j);
      ghost.push_back(static_cast<std::uint64_t>(owner[j]) * n + i);
      msg.push_back(static_cast<std::uint64_t>(owner[i]) * p + static_cast<std::uint64_t>(owner[j]));
      msg.push_back(static_cast<std::uint64_t>(owner[j]) * p + static_cast<std::uint64_t>(owner[i]));
    }
  for (auto* v : {&ghost, &msg}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  std::vector<double> per_list(static_cast<std::size_t>(p), 0.0), per_msg(static_cast<std::size_t>(p), 0.0),
      per_shell(static_cast<std::size_t>(p), 0.0);
  for (const auto g : ghost) per_list[g / n] += 1;
  for (const auto m : msg) per_msg[m / static_cast<std::uint64_t>(p)] += 1;
  // shell ghosts: the other bricks within r_list of each particle (faces, edges, corners)
  const double r = nl.r_list;
  for (std::size_t i = 0; i < n; ++i) {
    const double v[3] = {t.x[i], t.y[i], t.z[i]};
    std::array<double, 3> lo, hi;
    for (int a = 0; a < 3; ++a) {
      const double u = v[a] + 0.5 * t.box.length[a] - bc[i][a] * lb[a];
      lo[a] = u;
      hi[a] = lb[a] - u;
    }
    std::vector<int> seen;
    for (int ox = -1; ox <= 1; ++ox)
      for (int oy = -1; oy <= 1; ++oy)
        for (int oz = -1; oz <= 1; ++oz) {
          const int o[3] = {ox, oy, oz};
          double dist2 = 0;
          bool any = false;
          for (int a = 0; a < 3; ++a) {
            if (o[a] == 0) continue;
            any = true;
            const double f = o[a] < 0 ? lo[a] : hi[a];
            dist2 += f * f;
          }
          if (!any || dist2 >= r * r) continue;
          std::array<int, 3> nb;
          for (int a = 0; a < 3; ++a) nb[a] = ((bc[i][a] + o[a]) % d[a] + d[a]) % d[a];
          const int id = nb[0] + d[0] * (nb[1] + d[1] * nb[2]);
          if (id == owner[i] || std::find(seen.begin(), seen.end(), id) != seen.end()) continue;
          seen.push_back(id);
          per_shell[static_cast<std::size_t>(id)] += 1;
        }
  }
  Counts c;
  for (int b = 0; b < p; ++b) {
    const auto u = static_cast<std::size_t>(b);
    c.list_mean += per_list[u] / p;
    c.shell_mean += per_shell[u] / p;
    c.msg_mean += per_msg[u] / p;
    c.list_max = std::max(c.list_max, per_list[u]);
    c.shell_max = std::max(c.shell_max, per_shell[u]);
    c.msg_max = std::max(c.msg_max, per_msg[u]);
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: halo_count STATE_FILE [--tiles 1,2,5] [--ranks 2,4,...]\n");
    return 2;
  }
  std::vector<int> tiles = {1, 2, 5}, ranks = {2, 4, 8, 16, 32, 64, 128, 256, 512, 1000};
  for (int a = 2; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--tiles") tiles = parse_list(argv[a + 1]);
    else if (k == "--ranks") ranks = parse_list(argv[a + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const granular::bench::SavedState saved = granular::bench::read_state(argv[1]);
  std::printf("# state %s: N = %zu, strain %.2f, tangential %s; r_list = 1.3 sigma\n", argv[1],
              saved.state.size(), saved.strain, saved.tangential.c_str());
  std::printf("%9s %5s %12s %10s %10s %10s %10s %10s %8s %8s %8s\n", "N", "P", "split", "N/P",
              "list", "list_max", "shell", "shell_max", "list/own", "msg", "msg_max");
  for (const int k : tiles) {
    const Tiled t = tile(saved.state, k);
    const NeighbourList nl = NeighbourList::build(t.x.data(), t.y.data(), t.z.data(), t.x.size(), t.box, 1.3);
    for (const int p : ranks) {
      const std::array<int, 3> d = split(p);
      bool thin = false;  // a brick thinner than 2 r_list would need ghosts of ghosts
      for (int a = 0; a < 3; ++a) thin = thin || (d[a] > 1 && t.box.length[a] / d[a] < 2.0 * nl.r_list);
      if (thin) continue;
      const Counts c = count(t, nl, p);
      const double own = static_cast<double>(t.x.size()) / p;
      char s[32];
      std::snprintf(s, sizeof s, "%dx%dx%d", d[0], d[1], d[2]);
      std::printf("%9zu %5d %12s %10.0f %10.0f %10.0f %10.0f %10.0f %8.3f %8.1f %8.0f\n", t.x.size(), p, s, own,
                  c.list_mean, c.list_max, c.shell_mean, c.shell_max, c.list_mean / own, c.msg_mean, c.msg_max);
    }
    std::fflush(stdout);
  }
  return 0;
}
