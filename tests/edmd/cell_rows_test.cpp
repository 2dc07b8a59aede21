// Tier T0 (unit): the cell-ordered particle store granular::edmd::CellRows,
// sim/edmd/cell_rows.hpp.
//
// Every check is an exact invariant of the container, compared against a plain reference model
// (the cell of each id and the payload each id must carry): no tolerances are involved, payload
// doubles are only copied, never computed, so they must compare bit-equal.
//
// Invariants (checked by `check_layout`):
//   * per row r: begin(r, 0) == r * capacity(), begin(r, cx) is non-decreasing in cx,
//     begin(r, nc[0]) - begin(r, 0) == count(r) == number of reference particles in row r,
//     count(r) <= capacity();
//   * per cell (cx, cy, cz): the ids in [begin(r, cx), begin(r, cx + 1)) are exactly the
//     reference ids of that cell (as sorted sets), and slot_of(data()[k].id) == k;
//   * per id: data()[slot_of(id)].id == id and at(id) holds the reference x, v, t.
// After build() additionally the ids inside each cell are strictly increasing.
#include "sim/edmd/cell_rows.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "sim/core/vec.hpp"

namespace {

using granular::core::Int3;
using granular::core::Vec3;
using granular::edmd::CellRows;
using granular::edmd::HotSlot;

/// Reference model: cell and payload of every particle id.
struct Model {
  Int3 nc = Int3::Zero();
  std::vector<Int3> cell;
  std::vector<HotSlot> data;  // data[id].id == id
};

std::string cell_str(const Int3& c) {
  std::ostringstream os;
  os << '(' << c[0] << ',' << c[1] << ',' << c[2] << ')';
  return os.str();
}

bool same_payload(const HotSlot& a, const HotSlot& b) {
  return a.x == b.x && a.v == b.v && a.t == b.t;
}

/// Full layout check of `cr` against `m`; `ordered` also requires increasing ids within cells.
::testing::AssertionResult check_layout(const CellRows& cr, const Model& m, bool ordered) {
  const Int3& nc = m.nc;
  const std::size_t n = m.cell.size();
  const std::size_t rows = static_cast<std::size_t>(nc[1]) * static_cast<std::size_t>(nc[2]);
  const std::size_t cap = cr.capacity();

  // Expected ids per cell, in the row-major order (r, cx).
  std::vector<std::vector<std::int32_t>> want(rows * static_cast<std::size_t>(nc[0]));
  for (std::size_t id = 0; id < n; ++id) {
    const Int3& c = m.cell[id];
    want[cr.row(c) * static_cast<std::size_t>(nc[0]) + static_cast<std::size_t>(c[0])].push_back(
        static_cast<std::int32_t>(id));
  }

  std::size_t total = 0;
  for (std::int32_t cz = 0; cz < nc[2]; ++cz) {
    for (std::int32_t cy = 0; cy < nc[1]; ++cy) {
      const std::size_t r = cr.row(cy, cz);
      if (r != cr.row(Int3(0, cy, cz)))
        return ::testing::AssertionFailure() << "row(cy,cz) != row(Int3) for cy=" << cy
                                             << " cz=" << cz;
      if (cr.begin(r, 0) != r * cap)
        return ::testing::AssertionFailure()
               << "row " << r << ": begin(r,0)=" << cr.begin(r, 0) << " != r*cap=" << r * cap;
      std::size_t in_row = 0;
      for (std::int32_t cx = 0; cx < nc[0]; ++cx)
        in_row += want[r * static_cast<std::size_t>(nc[0]) + static_cast<std::size_t>(cx)].size();
      if (cr.count(r) != in_row)
        return ::testing::AssertionFailure()
               << "row " << r << ": count=" << cr.count(r) << " expected " << in_row;
      if (cr.begin(r, nc[0]) - cr.begin(r, 0) != cr.count(r))
        return ::testing::AssertionFailure()
               << "row " << r << ": begin(r,nc0)-begin(r,0)=" << cr.begin(r, nc[0]) - cr.begin(r, 0)
               << " != count=" << cr.count(r);
      if (cr.count(r) > cap)
        return ::testing::AssertionFailure()
               << "row " << r << ": count=" << cr.count(r) << " > capacity=" << cap;
      total += cr.count(r);

      for (std::int32_t cx = 0; cx < nc[0]; ++cx) {
        const std::size_t b = cr.begin(r, cx);
        const std::size_t e = cr.begin(r, cx + 1);
        const Int3 c(cx, cy, cz);
        if (e < b)
          return ::testing::AssertionFailure()
                 << "cell " << cell_str(c) << ": begin(cx+1)=" << e << " < begin(cx)=" << b;
        std::vector<std::int32_t> got;
        for (std::size_t k = b; k < e; ++k) {
          const std::int32_t id = cr.data()[k].id;
          if (id < 0 || static_cast<std::size_t>(id) >= n)
            return ::testing::AssertionFailure()
                   << "cell " << cell_str(c) << ": slot " << k << " holds invalid id " << id;
          if (cr.slot_of(static_cast<std::size_t>(id)) != static_cast<std::int32_t>(k))
            return ::testing::AssertionFailure()
                   << "slot " << k << " holds id " << id << " but slot_of(id)="
                   << cr.slot_of(static_cast<std::size_t>(id));
          if (ordered && !got.empty() && got.back() >= id)
            return ::testing::AssertionFailure()
                   << "cell " << cell_str(c) << ": ids not increasing after build (" << got.back()
                   << " then " << id << ")";
          got.push_back(id);
        }
        std::sort(got.begin(), got.end());
        const auto& w = want[r * static_cast<std::size_t>(nc[0]) + static_cast<std::size_t>(cx)];
        if (got != w) {
          auto f = ::testing::AssertionFailure();
          f << "cell " << cell_str(c) << ": ids {";
          for (auto i : got) f << ' ' << i;
          f << " } expected {";
          for (auto i : w) f << ' ' << i;
          return f << " }";
        }
      }
    }
  }
  if (total != n)
    return ::testing::AssertionFailure() << "sum of counts " << total << " != n " << n;

  for (std::size_t id = 0; id < n; ++id) {
    const std::int32_t s = cr.slot_of(id);
    if (s < 0) return ::testing::AssertionFailure() << "id " << id << ": slot_of = " << s;
    if (cr.data()[s].id != static_cast<std::int32_t>(id))
      return ::testing::AssertionFailure()
             << "id " << id << ": data()[slot_of].id = " << cr.data()[s].id;
    if (&cr.at(id) != cr.data() + s)
      return ::testing::AssertionFailure() << "id " << id << ": at(id) is not data()[slot_of]";
    if (!same_payload(cr.at(id), m.data[id]))
      return ::testing::AssertionFailure()
             << "id " << id << ": payload mismatch (x0 got " << cr.at(id).x[0] << " want "
             << m.data[id].x[0] << ", t got " << cr.at(id).t << " want " << m.data[id].t << ")";
  }
  return ::testing::AssertionSuccess();
}

Int3 random_cell(std::mt19937_64& rng, const Int3& nc) {
  std::uniform_int_distribution<std::int32_t> ux(0, nc[0] - 1), uy(0, nc[1] - 1),
      uz(0, nc[2] - 1);
  const std::int32_t x = ux(rng);
  const std::int32_t y = uy(rng);
  const std::int32_t z = uz(rng);
  return {x, y, z};
}

/// Payload of particle id: x[0] = id + 0.25 is unique to the particle, the rest is random.
HotSlot random_payload(std::mt19937_64& rng, std::size_t id) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  HotSlot s;
  s.x = Vec3(static_cast<double>(id) + 0.25, u(rng), u(rng));
  s.v = Vec3(u(rng), u(rng), u(rng));
  s.t = u(rng);
  s.id = static_cast<std::int32_t>(id);
  return s;
}

Model random_model(std::mt19937_64& rng, const Int3& nc, std::size_t n) {
  Model m;
  m.nc = nc;
  for (std::size_t id = 0; id < n; ++id) {
    m.cell.push_back(random_cell(rng, nc));
    m.data.push_back(random_payload(rng, id));
  }
  return m;
}

/// build() input: the payload with a junk id (build must set data[id].id = id itself).
std::vector<HotSlot> build_input(const Model& m) {
  std::vector<HotSlot> d = m.data;
  for (auto& s : d) s.id = 12345;
  return d;
}

// ---------------------------------------------------------------------------------------------
// 1. build()

TEST(CellRows, BuildLayoutRandomCells) {
  std::mt19937_64 rng(20240611);
  const Int3 nc(7, 5, 6);
  const Model m = random_model(rng, nc, 500);
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  EXPECT_TRUE(check_layout(cr, m, /*ordered=*/true));
}

TEST(CellRows, BuildLayoutFourXCells) {
  std::mt19937_64 rng(77);
  const Int3 nc(4, 3, 5);
  const Model m = random_model(rng, nc, 500);
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  EXPECT_TRUE(check_layout(cr, m, /*ordered=*/true));
}

TEST(CellRows, BuildLayoutWithEmptyRowsAndCells) {
  // Particles only in rows with even cy and only in x cells 1 and 5: many empty cells (also at
  // the row's start and end) and entirely empty rows.
  std::mt19937_64 rng(5150);
  const Int3 nc(7, 5, 6);
  Model m;
  m.nc = nc;
  std::uniform_int_distribution<int> coin(0, 1), uy(0, 2), uz(0, nc[2] - 1);
  for (std::size_t id = 0; id < 500; ++id) {
    m.cell.emplace_back(coin(rng) ? 1 : 5, 2 * uy(rng), uz(rng));
    m.data.push_back(random_payload(rng, id));
  }
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  EXPECT_TRUE(check_layout(cr, m, /*ordered=*/true));
  EXPECT_EQ(cr.count(cr.row(1, 0)), 0u);
}

TEST(CellRows, BuildSingleXCellAndSingleCell) {
  std::mt19937_64 rng(3);
  for (const Int3& nc : {Int3(1, 4, 3), Int3(1, 1, 1), Int3(2, 1, 1)}) {
    const Model m = random_model(rng, nc, 200);
    CellRows cr;
    cr.build(nc, m.cell, build_input(m));
    EXPECT_TRUE(check_layout(cr, m, /*ordered=*/true)) << "nc=" << cell_str(nc);
  }
}

TEST(CellRows, BuildIsDeterministic) {
  std::mt19937_64 rng(99);
  const Int3 nc(7, 5, 6);
  const Model m = random_model(rng, nc, 500);
  CellRows a, b;
  a.build(nc, m.cell, build_input(m));
  b.build(nc, m.cell, build_input(m));
  ASSERT_EQ(a.capacity(), b.capacity());
  for (std::size_t id = 0; id < m.cell.size(); ++id) EXPECT_EQ(a.slot_of(id), b.slot_of(id));
}

// ---------------------------------------------------------------------------------------------
// 3. count(row)

TEST(CellRows, CountMatchesRowPopulation) {
  std::mt19937_64 rng(4242);
  const Int3 nc(7, 5, 6);
  const Model m = random_model(rng, nc, 500);
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  std::vector<std::size_t> per_row(static_cast<std::size_t>(nc[1] * nc[2]), 0);
  for (const auto& c : m.cell) ++per_row[static_cast<std::size_t>(c[2] * nc[1] + c[1])];
  std::size_t total = 0;
  for (std::int32_t cz = 0; cz < nc[2]; ++cz)
    for (std::int32_t cy = 0; cy < nc[1]; ++cy) {
      const std::size_t r = cr.row(cy, cz);
      EXPECT_EQ(r, static_cast<std::size_t>(cz * nc[1] + cy));
      EXPECT_EQ(cr.count(r), per_row[r]) << "row " << r;
      EXPECT_EQ(cr.begin(r, nc[0]) - cr.begin(r, 0), cr.count(r)) << "row " << r;
      total += cr.count(r);
    }
  EXPECT_EQ(total, m.cell.size());
}

// ---------------------------------------------------------------------------------------------
// Small deterministic moves: step_x, remove and insert on a hand-made layout.

TEST(CellRows, StepRemoveInsertSmallRow) {
  // One row of 4 x cells; cells hold ids {0,1} {} {2} {3,4}.
  const Int3 nc(4, 1, 1);
  Model m;
  m.nc = nc;
  m.cell = {Int3(0, 0, 0), Int3(0, 0, 0), Int3(2, 0, 0), Int3(3, 0, 0), Int3(3, 0, 0)};
  std::mt19937_64 rng(1);
  for (std::size_t id = 0; id < m.cell.size(); ++id) m.data.push_back(random_payload(rng, id));
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  ASSERT_TRUE(check_layout(cr, m, true));

  // id 0: cell 0 -> 1 (into an empty cell), then 1 -> 2, then back 2 -> 1.
  cr.step_x(m.cell[0], 0, +1);
  m.cell[0][0] = 1;
  ASSERT_TRUE(check_layout(cr, m, false));
  cr.step_x(m.cell[0], 0, +1);
  m.cell[0][0] = 2;
  ASSERT_TRUE(check_layout(cr, m, false));
  cr.step_x(m.cell[0], 0, -1);
  m.cell[0][0] = 1;
  ASSERT_TRUE(check_layout(cr, m, false));
  // id 4: cell 3 -> 2.
  cr.step_x(m.cell[4], 4, -1);
  m.cell[4][0] = 2;
  ASSERT_TRUE(check_layout(cr, m, false));

  // x wrap of id 1 (cell 0 -> 3) via remove + insert; the returned data is the particle's.
  HotSlot s = cr.remove(m.cell[1], 1);
  EXPECT_EQ(s.id, 1);
  EXPECT_TRUE(same_payload(s, m.data[1]));
  EXPECT_EQ(cr.slot_of(1), -1);
  EXPECT_EQ(cr.count(0), 4u);
  s.t = 17.5;
  m.data[1].t = 17.5;
  cr.insert(Int3(3, 0, 0), s);
  m.cell[1] = Int3(3, 0, 0);
  ASSERT_TRUE(check_layout(cr, m, false));

  // Empty the row completely, then refill it.
  std::vector<HotSlot> out;
  for (std::size_t id = 0; id < 5; ++id) out.push_back(cr.remove(m.cell[id], id));
  EXPECT_EQ(cr.count(0), 0u);
  for (std::int32_t cx = 0; cx <= nc[0]; ++cx) EXPECT_EQ(cr.begin(0, cx), 0u);
  for (std::size_t id = 0; id < 5; ++id) {
    EXPECT_TRUE(same_payload(out[id], m.data[id])) << "id " << id;
    m.cell[id] = Int3(static_cast<std::int32_t>((id * 3) % 4), 0, 0);
    cr.insert(m.cell[id], out[id]);
  }
  EXPECT_TRUE(check_layout(cr, m, false));
}

// ---------------------------------------------------------------------------------------------
// 2. Long random operation sequences against the reference model.

struct RunStats {
  std::size_t steps = 0, wraps = 0, moves = 0, row_moves = 0, grows = 0;
};

/// Runs `ops` random operations on a store built from a random model; returns the stats. A
/// phase in the middle crowds one row with most particles (which must make the store grow).
void random_sequence(std::uint64_t seed, const Int3& nc, std::size_t n, std::size_t ops,
                     bool crowd, RunStats& st) {
  std::mt19937_64 rng(seed);
  Model m = random_model(rng, nc, n);
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  ASSERT_TRUE(check_layout(cr, m, true));

  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::uniform_int_distribution<int> op_kind(0, 9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<std::int32_t> ux(0, nc[0] - 1);
  const Int3 hot(0, nc[1] / 2, nc[2] / 2);  // the row to crowd (cx ignored)
  const std::size_t crowd_begin = ops / 3, crowd_end = ops / 2;

  // Moves id to cell `to` by remove + insert, checking and refreshing the payload on the way.
  auto move_to = [&](std::size_t id, const Int3& to, std::size_t op) {
    const std::size_t cap_before = cr.capacity();
    HotSlot s = cr.remove(m.cell[id], id);
    ASSERT_EQ(s.id, static_cast<std::int32_t>(id)) << "op " << op;
    ASSERT_TRUE(same_payload(s, m.data[id])) << "op " << op << ": remove returned wrong data";
    ASSERT_EQ(cr.slot_of(id), -1) << "op " << op;
    s.v = Vec3(u(rng), u(rng), u(rng));
    s.t = u(rng);
    m.data[id] = s;
    if (cr.row(to) != cr.row(m.cell[id])) ++st.row_moves;
    cr.insert(to, s);
    m.cell[id] = to;
    if (cr.capacity() != cap_before) {
      ++st.grows;
      ASSERT_GT(cr.capacity(), cap_before) << "op " << op;
      ASSERT_TRUE(check_layout(cr, m, false)) << "after grow at op " << op;
    }
  };

  const std::size_t cap0 = cr.capacity();
  for (std::size_t op = 0; op < ops; ++op) {
    const std::size_t id = pick(rng);
    const Int3 c = m.cell[id];
    const bool crowding = crowd && op >= crowd_begin && op < crowd_end;
    const int kind = op_kind(rng);
    if (crowding && kind < 7) {
      // Crowding phase: pull particles into the hot row (at a random x cell).
      move_to(id, Int3(ux(rng), hot[1], hot[2]), op);
      ++st.moves;
    } else if (kind < 5) {
      // step_x, only where the x neighbour exists without wrap.
      const int dir = (rng() & 1U) ? +1 : -1;
      const std::int32_t nx = c[0] + dir;
      if (nx >= 0 && nx < nc[0]) {
        cr.step_x(c, id, dir);
        m.cell[id][0] = nx;
        ++st.steps;
      }
    } else if (kind < 7) {
      // x wrap (periodic in x): from the first to the last x cell or back; else any x cell in
      // the same row.
      Int3 to = c;
      if (c[0] == 0) {
        to[0] = nc[0] - 1;
        ++st.wraps;
      } else if (c[0] == nc[0] - 1) {
        to[0] = 0;
        ++st.wraps;
      } else {
        to[0] = ux(rng);
      }
      move_to(id, to, op);
      ++st.moves;
    } else if (kind < 9) {
      // Anywhere (another row in most cases, possibly the same cell).
      move_to(id, random_cell(rng, nc), op);
      ++st.moves;
    } else {
      // Edit the payload in place through at(id); it must stay with the particle.
      HotSlot& h = cr.at(id);
      h.t = u(rng);
      h.x[2] = u(rng);
      m.data[id].t = h.t;
      m.data[id].x[2] = h.x[2];
    }
    if (::testing::Test::HasFatalFailure()) return;
    if (op % 1000 == 999) {
      ASSERT_TRUE(check_layout(cr, m, false)) << "after op " << op;
    }
    if (crowd && op + 1 == crowd_end) {
      // End of the crowding phase: the hot row is crowded, the store must have grown.
      std::size_t in_hot = 0;
      for (const auto& cc : m.cell) in_hot += (cc[1] == hot[1] && cc[2] == hot[2]) ? 1 : 0;
      EXPECT_GT(in_hot, cap0) << "test setup: the hot row did not exceed the initial capacity";
      EXPECT_GT(cr.capacity(), cap0);
      EXPECT_EQ(cr.count(cr.row(hot)), in_hot);
      ASSERT_TRUE(check_layout(cr, m, false)) << "after crowding phase";
    }
  }
  ASSERT_TRUE(check_layout(cr, m, false)) << "at end";
}

TEST(CellRows, RandomSequenceMatchesModel) {
  RunStats st;
  random_sequence(0xC0FFEEULL, Int3(7, 5, 6), 500, 200000, /*crowd=*/true, st);
  // The sequence really exercised every kind of operation.
  EXPECT_GT(st.steps, 10000u);
  EXPECT_GT(st.wraps, 1000u);
  EXPECT_GT(st.row_moves, 10000u);
  EXPECT_GE(st.grows, 1u);
}

TEST(CellRows, RandomSequenceFourXCells) {
  RunStats st;
  random_sequence(0xBADC0DEULL, Int3(4, 3, 2), 500, 50000, /*crowd=*/true, st);
  EXPECT_GT(st.steps, 1000u);
  EXPECT_GT(st.wraps, 1000u);
  EXPECT_GE(st.grows, 1u);
}

TEST(CellRows, RandomSequenceDegenerateGrids) {
  // nc[0] = 1 (no step_x possible, a "wrap" re-inserts into the same cell), nc[0] = 2 (every
  // cell is a wrap cell) and a single row.
  for (const Int3& nc : {Int3(1, 3, 2), Int3(2, 2, 2), Int3(5, 1, 1)}) {
    RunStats st;
    random_sequence(0x5EEDULL + static_cast<std::uint64_t>(nc[0]), nc, 150, 20000,
                    /*crowd=*/nc[1] * nc[2] > 1, st);
    if (::testing::Test::HasFatalFailure()) FAIL() << "nc=" << cell_str(nc);
  }
}

}  // namespace
