// Tier T0 (unit): the cell-ordered particle store granular::edmd::CellRows,
// sim/edmd/cell_rows.hpp.
//
// Every check is an exact invariant of the container, compared against a plain reference model
// (the cell of each id and the payload each id must carry): no tolerances are involved, payload
// doubles are only copied, never computed, so they must compare bit-equal.
//
// Row geometry (independent reference, `Geometry`): a line of nc[0] x cells with the same
// (cy, cz) is cut into nchunk = ceil(nc[0] / kMaxRowCells) rows of w = ceil(nc[0] / nchunk)
// consecutive x cells (the last row may have fewer real cells); x cell cx is in chunk cx / w at
// local index cx % w, and its row is (cz * nc[1] + cy) * nchunk + cx / w.
//
// Invariants (checked by `check_layout`):
//   * geometry: cells_per_row() == w; for every cell row(c) == row(cx, cy, cz) == the formula,
//     local(cx) == cx % w;
//   * per row r: begin(r, 0) == base(r), the rows' slot ranges [base(r), base(r) + capacity(r))
//     lie inside [0, slot_count()) and do not overlap, capacity(r) <= capacity(),
//     starts(r)[l] == begin(r, l) - base(r), begin(r, l) is non-decreasing in l,
//     begin(r, w) - begin(r, 0) == count(r) == number of reference particles in row r (i.e. in
//     the cells of that chunk only), count(r) <= capacity(r);
//     the local cells of the last chunk that have no real x cell stay empty;
//   * per cell (cx, cy, cz): the ids in [begin(row(c), local(cx)), begin(row(c), local(cx) + 1))
//     are exactly the reference ids of that cell (as sorted sets), and slot_of(data()[k].id) == k;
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

/// Reference row geometry, computed independently of the container.
struct Geometry {
  std::int32_t nchunk = 1;  ///< rows per line of x cells
  std::int32_t w = 1;       ///< cells per row
  Int3 nc = Int3::Zero();

  explicit Geometry(const Int3& n) : nc(n) {
    nchunk =
        std::max<std::int32_t>(1, (nc[0] + CellRows::kMaxRowCells - 1) / CellRows::kMaxRowCells);
    w = (nc[0] + nchunk - 1) / nchunk;
  }
  [[nodiscard]] std::int32_t chunk(std::int32_t cx) const { return cx / w; }
  [[nodiscard]] std::int32_t local(std::int32_t cx) const { return cx % w; }
  [[nodiscard]] std::size_t row(std::int32_t cx, std::int32_t cy, std::int32_t cz) const {
    return (static_cast<std::size_t>(cz) * static_cast<std::size_t>(nc[1]) +
            static_cast<std::size_t>(cy)) *
               static_cast<std::size_t>(nchunk) +
           static_cast<std::size_t>(chunk(cx));
  }
  [[nodiscard]] std::size_t row(const Int3& c) const { return row(c[0], c[1], c[2]); }
  [[nodiscard]] std::size_t rows() const {
    return static_cast<std::size_t>(nc[1]) * static_cast<std::size_t>(nc[2]) *
           static_cast<std::size_t>(nchunk);
  }
  [[nodiscard]] std::size_t cell_index(const Int3& c) const {
    return (static_cast<std::size_t>(c[2]) * static_cast<std::size_t>(nc[1]) +
            static_cast<std::size_t>(c[1])) *
               static_cast<std::size_t>(nc[0]) +
           static_cast<std::size_t>(c[0]);
  }
};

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

/// Checks cells_per_row(), local(), same_row() and row() against `Geometry` (no particles
/// involved).
::testing::AssertionResult check_geometry(const CellRows& cr, const Int3& nc) {
  const Geometry g(nc);
  if (cr.cells_per_row() != g.w)
    return ::testing::AssertionFailure()
           << "nc=" << cell_str(nc) << ": cells_per_row()=" << cr.cells_per_row() << " expected "
           << g.w;
  for (std::int32_t cx = 0; cx < nc[0]; ++cx) {
    if (cr.local(cx) != g.local(cx))
      return ::testing::AssertionFailure() << "nc=" << cell_str(nc) << ": local(" << cx
                                           << ")=" << cr.local(cx) << " expected " << g.local(cx);
    for (std::int32_t bx = 0; bx < nc[0]; ++bx)
      if (cr.same_row(cx, bx) != (g.chunk(cx) == g.chunk(bx)))
        return ::testing::AssertionFailure()
               << "nc=" << cell_str(nc) << ": same_row(" << cx << "," << bx
               << ")=" << cr.same_row(cx, bx) << " expected " << (g.chunk(cx) == g.chunk(bx));
    for (std::int32_t cz = 0; cz < nc[2]; ++cz)
      for (std::int32_t cy = 0; cy < nc[1]; ++cy) {
        const std::size_t want = g.row(cx, cy, cz);
        if (cr.row(cx, cy, cz) != want || cr.row(Int3(cx, cy, cz)) != want)
          return ::testing::AssertionFailure()
                 << "nc=" << cell_str(nc) << ": row" << cell_str(Int3(cx, cy, cz)) << "="
                 << cr.row(cx, cy, cz) << " / row(Int3)=" << cr.row(Int3(cx, cy, cz))
                 << " expected " << want;
      }
  }
  return ::testing::AssertionSuccess();
}

/// Full layout check of `cr` against `m`; `ordered` also requires increasing ids within cells.
::testing::AssertionResult check_layout(const CellRows& cr, const Model& m, bool ordered) {
  const Int3& nc = m.nc;
  const Geometry g(nc);
  const std::size_t n = m.cell.size();
  const std::size_t cap = cr.capacity();
  const std::int32_t w = g.w;
  if (cr.cells_per_row() != w)
    return ::testing::AssertionFailure()
           << "cells_per_row()=" << cr.cells_per_row() << " expected " << w;

  // Expected ids per cell (indexed by Geometry::cell_index) and per row.
  std::vector<std::vector<std::int32_t>> want(static_cast<std::size_t>(nc[0]) *
                                              static_cast<std::size_t>(nc[1]) *
                                              static_cast<std::size_t>(nc[2]));
  std::vector<std::size_t> per_row(g.rows(), 0);
  for (std::size_t id = 0; id < n; ++id) {
    const Int3& c = m.cell[id];
    want[g.cell_index(c)].push_back(static_cast<std::int32_t>(id));
    ++per_row[g.row(c)];
  }

  std::size_t total = 0;
  std::vector<char> owned(cr.slot_count(), 0);  // slots already claimed by a row
  for (std::int32_t cz = 0; cz < nc[2]; ++cz) {
    for (std::int32_t cy = 0; cy < nc[1]; ++cy) {
      for (std::int32_t k = 0; k < g.nchunk; ++k) {
        const std::int32_t x0 = k * w;  // first x cell of the chunk
        const std::size_t r = cr.row(x0, cy, cz);
        if (r != g.row(x0, cy, cz))
          return ::testing::AssertionFailure() << "row(" << x0 << "," << cy << "," << cz
                                               << ")=" << r << " expected " << g.row(x0, cy, cz);
        if (cr.begin(r, 0) != cr.base(r))
          return ::testing::AssertionFailure()
                 << "row " << r << ": begin(r,0)=" << cr.begin(r, 0) << " != base=" << cr.base(r);
        if (cr.capacity(r) > cap || cr.base(r) + cr.capacity(r) > cr.slot_count())
          return ::testing::AssertionFailure()
                 << "row " << r << ": slots [" << cr.base(r) << ", +" << cr.capacity(r)
                 << ") beyond slot_count=" << cr.slot_count() << " or capacity()=" << cap;
        for (std::size_t k = cr.base(r); k < cr.base(r) + cr.capacity(r); ++k) {
          if (owned[k])
            return ::testing::AssertionFailure()
                   << "row " << r << ": slot " << k << " also belongs to another row";
          owned[k] = 1;
        }
        if (cr.count(r) != per_row[r])
          return ::testing::AssertionFailure()
                 << "row " << r << ": count=" << cr.count(r) << " expected " << per_row[r];
        if (cr.begin(r, w) - cr.begin(r, 0) != cr.count(r))
          return ::testing::AssertionFailure()
                 << "row " << r << ": begin(r,w)-begin(r,0)=" << cr.begin(r, w) - cr.begin(r, 0)
                 << " != count=" << cr.count(r);
        if (cr.count(r) > cr.capacity(r))
          return ::testing::AssertionFailure()
                 << "row " << r << ": count=" << cr.count(r) << " > capacity(r)=" << cr.capacity(r);
        for (std::int32_t l = 0; l <= w; ++l)
          if (cr.base(r) + static_cast<std::size_t>(cr.starts(r)[l]) != cr.begin(r, l))
            return ::testing::AssertionFailure()
                   << "row " << r << ": base+starts[" << l << "] != begin(r," << l << ")";
        // All starts in [0, count] and non-decreasing before any slot is read.
        for (std::int32_t l = 0; l < w; ++l)
          if (cr.starts(r)[l] < 0 || cr.starts(r)[l] > cr.starts(r)[l + 1])
            return ::testing::AssertionFailure()
                   << "row " << r << ": starts[" << l << "]=" << cr.starts(r)[l]
                   << " not in [0, starts[" << l + 1 << "]=" << cr.starts(r)[l + 1] << "]";
        total += cr.count(r);

        for (std::int32_t l = 0; l < w; ++l) {
          const std::int32_t cx = x0 + l;
          const std::size_t b = cr.begin(r, l);
          const std::size_t e = cr.begin(r, l + 1);
          if (e < b)
            return ::testing::AssertionFailure() << "row " << r << ": begin(r," << l + 1
                                                 << ")=" << e << " < begin(r," << l << ")=" << b;
          if (cx >= nc[0]) {
            // Local cell past the line's end (last chunk only): must stay empty.
            if (e != b)
              return ::testing::AssertionFailure()
                     << "row " << r << ": local cell " << l << " (no x cell, cx=" << cx
                     << ") holds " << e - b << " particles";
            continue;
          }
          const Int3 c(cx, cy, cz);
          if (cr.row(c) != r || cr.local(cx) != l)
            return ::testing::AssertionFailure()
                   << "cell " << cell_str(c) << ": row/local " << cr.row(c) << "/" << cr.local(cx)
                   << " expected " << r << "/" << l;
          std::vector<std::int32_t> got;
          for (std::size_t s = b; s < e; ++s) {
            const std::int32_t id = cr.data()[s].id;
            if (id < 0 || static_cast<std::size_t>(id) >= n)
              return ::testing::AssertionFailure()
                     << "cell " << cell_str(c) << ": slot " << s << " holds invalid id " << id;
            if (cr.slot_of(static_cast<std::size_t>(id)) != static_cast<std::int32_t>(s))
              return ::testing::AssertionFailure()
                     << "slot " << s << " holds id " << id
                     << " but slot_of(id)=" << cr.slot_of(static_cast<std::size_t>(id));
            if (g.row(m.cell[static_cast<std::size_t>(id)]) != r)
              return ::testing::AssertionFailure()
                     << "row " << r << " holds id " << id << " of cell "
                     << cell_str(m.cell[static_cast<std::size_t>(id)]) << " (row "
                     << g.row(m.cell[static_cast<std::size_t>(id)]) << ")";
            if (ordered && !got.empty() && got.back() >= id)
              return ::testing::AssertionFailure()
                     << "cell " << cell_str(c) << ": ids not increasing after build (" << got.back()
                     << " then " << id << ")";
            got.push_back(id);
          }
          std::sort(got.begin(), got.end());
          const auto& wc = want[g.cell_index(c)];
          if (got != wc) {
            auto f = ::testing::AssertionFailure();
            f << "cell " << cell_str(c) << ": ids {";
            for (auto i : got) f << ' ' << i;
            f << " } expected {";
            for (auto i : wc) f << ' ' << i;
            return f << " }";
          }
        }
      }
    }
  }
  if (total != n)
    return ::testing::AssertionFailure() << "sum of counts " << total << " != n " << n;

  for (std::size_t id = 0; id < n; ++id) {
    const std::int32_t s = cr.slot_of(id);
    if (s < 0) return ::testing::AssertionFailure() << "id " << id << ": slot_of = " << s;
    const std::size_t r = g.row(m.cell[id]);
    if (static_cast<std::size_t>(s) < cr.base(r) ||
        static_cast<std::size_t>(s) >= cr.base(r) + cr.count(r))
      return ::testing::AssertionFailure()
             << "id " << id << ": slot " << s << " outside its row " << r;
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
  std::uniform_int_distribution<std::int32_t> ux(0, nc[0] - 1), uy(0, nc[1] - 1), uz(0, nc[2] - 1);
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
// 0. Row geometry: chunking of long x lines, local(), same_row(), row().

TEST(CellRows, GeometryMatchesFormulaForAllLineLengths) {
  // Every nc[0] up to a bit over 6 chunks: w <= kMaxRowCells, the chunks cover the line and the
  // last one is not empty; local/same_row/row agree with the formula.
  std::mt19937_64 rng(8);
  for (std::int32_t nx = 1; nx <= 200; ++nx) {
    const Int3 nc(nx, 2, 3);
    const Geometry g(nc);
    ASSERT_LE(g.w, CellRows::kMaxRowCells) << "nx=" << nx;
    ASSERT_GE(g.nchunk * g.w, nx) << "nx=" << nx;
    ASSERT_LT((g.nchunk - 1) * g.w, nx) << "nx=" << nx << ": empty last chunk";
    const Model m = random_model(rng, nc, 20);
    CellRows cr;
    cr.build(nc, m.cell, build_input(m));
    ASSERT_TRUE(check_geometry(cr, nc));
    ASSERT_TRUE(check_layout(cr, m, /*ordered=*/true)) << "nx=" << nx;
    // The last cell of the grid is in the last row.
    EXPECT_EQ(cr.row(nx - 1, nc[1] - 1, nc[2] - 1), g.rows() - 1) << "nx=" << nx;
  }
}

TEST(CellRows, GeometryExplicitValues) {
  struct Case {
    std::int32_t nx, w;
  };
  // 32 -> one row; 33 -> 17 + 16; 64 -> 32 + 32; 65 -> 22 + 22 + 21; 70 -> 24 + 24 + 22.
  for (const Case& k : {Case{1, 1}, Case{7, 7}, Case{32, 32}, Case{33, 17}, Case{64, 32},
                        Case{65, 22}, Case{70, 24}, Case{96, 32}, Case{97, 25}}) {
    CellRows cr;
    cr.build(Int3(k.nx, 1, 1), {}, {});
    EXPECT_EQ(cr.cells_per_row(), k.w) << "nx=" << k.nx;
  }

  {  // nc = (70, 3, 2): rows of x cells [0, 24), [24, 48), [48, 70); 3 * 3 * 2 = 18 rows.
    const Int3 nc(70, 3, 2);
    std::mt19937_64 rng(70);
    const Model m = random_model(rng, nc, 300);
    CellRows cr;
    cr.build(nc, m.cell, build_input(m));
    ASSERT_TRUE(check_geometry(cr, nc));
    EXPECT_EQ(cr.cells_per_row(), 24);
    EXPECT_TRUE(cr.same_row(0, 23));
    EXPECT_FALSE(cr.same_row(23, 24));
    EXPECT_FALSE(cr.same_row(24, 23));
    EXPECT_TRUE(cr.same_row(24, 47));
    EXPECT_FALSE(cr.same_row(47, 48));
    EXPECT_TRUE(cr.same_row(48, 69));
    EXPECT_FALSE(cr.same_row(69, 0));  // the x wrap always changes row here
    EXPECT_EQ(cr.local(0), 0);
    EXPECT_EQ(cr.local(23), 23);
    EXPECT_EQ(cr.local(24), 0);
    EXPECT_EQ(cr.local(48), 0);
    EXPECT_EQ(cr.local(69), 21);
    EXPECT_EQ(cr.row(0, 0, 0), 0u);
    EXPECT_EQ(cr.row(23, 0, 0), 0u);
    EXPECT_EQ(cr.row(24, 0, 0), 1u);
    EXPECT_EQ(cr.row(69, 0, 0), 2u);
    EXPECT_EQ(cr.row(0, 1, 0), 3u);
    EXPECT_EQ(cr.row(30, 2, 1), static_cast<std::size_t>((1 * 3 + 2) * 3 + 1));
    EXPECT_EQ(cr.row(69, 2, 1), 17u);
    EXPECT_EQ(cr.row(Int3(69, 2, 1)), 17u);
    EXPECT_TRUE(check_layout(cr, m, /*ordered=*/true));
  }
  {  // nc = (33, 2, 2): rows of x cells [0, 17), [17, 33); 2 * 2 * 2 = 8 rows.
    const Int3 nc(33, 2, 2);
    std::mt19937_64 rng(33);
    const Model m = random_model(rng, nc, 300);
    CellRows cr;
    cr.build(nc, m.cell, build_input(m));
    ASSERT_TRUE(check_geometry(cr, nc));
    EXPECT_EQ(cr.cells_per_row(), 17);
    EXPECT_TRUE(cr.same_row(0, 16));
    EXPECT_FALSE(cr.same_row(16, 17));
    EXPECT_TRUE(cr.same_row(17, 32));
    EXPECT_FALSE(cr.same_row(32, 0));
    EXPECT_EQ(cr.local(16), 16);
    EXPECT_EQ(cr.local(17), 0);
    EXPECT_EQ(cr.local(32), 15);
    EXPECT_EQ(cr.row(16, 0, 0), 0u);
    EXPECT_EQ(cr.row(17, 0, 0), 1u);
    EXPECT_EQ(cr.row(0, 1, 0), 2u);
    EXPECT_EQ(cr.row(17, 1, 1), 7u);
    EXPECT_TRUE(check_layout(cr, m, /*ordered=*/true));
  }
}

// ---------------------------------------------------------------------------------------------
// 1. build()

TEST(CellRows, BuildLayoutRandomCells) {
  std::mt19937_64 rng(20240611);
  const Int3 nc(7, 5, 6);
  const Model m = random_model(rng, nc, 500);
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  EXPECT_TRUE(check_geometry(cr, nc));
  EXPECT_EQ(cr.cells_per_row(), 7);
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

TEST(CellRows, BuildLayoutChunkedLines) {
  std::mt19937_64 rng(4711);
  for (const Int3& nc : {Int3(70, 3, 2), Int3(33, 2, 2), Int3(64, 2, 1), Int3(65, 1, 2)}) {
    const Model m = random_model(rng, nc, 800);
    CellRows cr;
    cr.build(nc, m.cell, build_input(m));
    EXPECT_TRUE(check_layout(cr, m, /*ordered=*/true)) << "nc=" << cell_str(nc);
  }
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
  EXPECT_EQ(cr.count(cr.row(0, 1, 0)), 0u);
}

TEST(CellRows, BuildLayoutChunkedWithEmptyChunks) {
  // nc = (70, 3, 2): particles only at the two edges of the middle chunk (x cells 24 and 47) and
  // in the last real cell 69 of the short last chunk: chunk 0 rows are empty, the middle rows
  // have particles only in their first and last local cell.
  std::mt19937_64 rng(2470);
  const Int3 nc(70, 3, 2);
  Model m;
  m.nc = nc;
  std::uniform_int_distribution<int> pick_x(0, 2), uy(0, nc[1] - 1), uz(0, nc[2] - 1);
  const std::int32_t xs[3] = {24, 47, 69};
  for (std::size_t id = 0; id < 400; ++id) {
    m.cell.emplace_back(xs[pick_x(rng)], uy(rng), uz(rng));
    m.data.push_back(random_payload(rng, id));
  }
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  EXPECT_TRUE(check_layout(cr, m, /*ordered=*/true));
  for (std::int32_t cz = 0; cz < nc[2]; ++cz)
    for (std::int32_t cy = 0; cy < nc[1]; ++cy) {
      EXPECT_EQ(cr.count(cr.row(0, cy, cz)), 0u);
      const std::size_t r = cr.row(30, cy, cz);
      EXPECT_EQ(cr.begin(r, 1), cr.begin(r, 23)) << "middle local cells must be empty";
      const std::size_t r2 = cr.row(50, cy, cz);
      EXPECT_EQ(cr.begin(r2, 0), cr.begin(r2, 21)) << "last chunk: only local cell 21 used";
      EXPECT_EQ(cr.begin(r2, 22), cr.begin(r2, 24)) << "last chunk: phantom cells empty";
    }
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
  for (const Int3& nc : {Int3(7, 5, 6), Int3(70, 3, 2)}) {
    const Model m = random_model(rng, nc, 500);
    CellRows a, b;
    a.build(nc, m.cell, build_input(m));
    b.build(nc, m.cell, build_input(m));
    ASSERT_EQ(a.capacity(), b.capacity());
    for (std::size_t id = 0; id < m.cell.size(); ++id)
      EXPECT_EQ(a.slot_of(id), b.slot_of(id)) << "nc=" << cell_str(nc) << " id " << id;
  }
}

// ---------------------------------------------------------------------------------------------
// 3. count(row)

TEST(CellRows, CountMatchesRowPopulation) {
  std::mt19937_64 rng(4242);
  for (const Int3& nc : {Int3(7, 5, 6), Int3(70, 3, 2), Int3(33, 2, 2)}) {
    const Geometry g(nc);
    const Model m = random_model(rng, nc, 500);
    CellRows cr;
    cr.build(nc, m.cell, build_input(m));
    std::vector<std::size_t> per_row(g.rows(), 0);
    for (const auto& c : m.cell) ++per_row[g.row(c)];
    std::size_t total = 0;
    for (std::int32_t cz = 0; cz < nc[2]; ++cz)
      for (std::int32_t cy = 0; cy < nc[1]; ++cy)
        for (std::int32_t k = 0; k < g.nchunk; ++k) {
          const std::size_t r = cr.row(k * g.w, cy, cz);
          EXPECT_EQ(r, static_cast<std::size_t>((cz * nc[1] + cy) * g.nchunk + k));
          EXPECT_EQ(cr.count(r), per_row[r]) << "nc=" << cell_str(nc) << " row " << r;
          EXPECT_EQ(cr.begin(r, cr.cells_per_row()) - cr.begin(r, 0), cr.count(r))
              << "nc=" << cell_str(nc) << " row " << r;
          total += cr.count(r);
        }
    EXPECT_EQ(total, m.cell.size()) << "nc=" << cell_str(nc);
  }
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
  ASSERT_EQ(cr.cells_per_row(), 4);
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
  for (std::int32_t l = 0; l <= cr.cells_per_row(); ++l) EXPECT_EQ(cr.begin(0, l), 0u);
  for (std::size_t id = 0; id < 5; ++id) {
    EXPECT_TRUE(same_payload(out[id], m.data[id])) << "id " << id;
    m.cell[id] = Int3(static_cast<std::int32_t>((id * 3) % 4), 0, 0);
    cr.insert(m.cell[id], out[id]);
  }
  EXPECT_TRUE(check_layout(cr, m, false));
}

TEST(CellRows, ChunkBoundaryMovesSmall) {
  // One line of 33 x cells = row 0 (x cells 0..16) and row 1 (x cells 17..32, 16 real cells;
  // local cell 16 of row 1 has no x cell). Ids: 0 @15, 1 @16, 2 @17, 3 @32, 4 @0, 5 @16.
  const Int3 nc(33, 1, 1);
  Model m;
  m.nc = nc;
  m.cell = {Int3(15, 0, 0), Int3(16, 0, 0), Int3(17, 0, 0),
            Int3(32, 0, 0), Int3(0, 0, 0),  Int3(16, 0, 0)};
  std::mt19937_64 rng(2);
  for (std::size_t id = 0; id < m.cell.size(); ++id) m.data.push_back(random_payload(rng, id));
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  ASSERT_EQ(cr.cells_per_row(), 17);
  ASSERT_TRUE(check_layout(cr, m, true));
  ASSERT_EQ(cr.count(0), 4u);
  ASSERT_EQ(cr.count(1), 2u);

  // Moves id to cell `to` by remove + insert (the engine's path across rows).
  auto move_to = [&](std::size_t id, const Int3& to) {
    HotSlot s = cr.remove(m.cell[id], id);
    ASSERT_EQ(s.id, static_cast<std::int32_t>(id));
    ASSERT_TRUE(same_payload(s, m.data[id]));
    ASSERT_EQ(cr.slot_of(id), -1);
    s.t += 1.0;
    m.data[id] = s;
    cr.insert(to, s);
    m.cell[id] = to;
  };

  // id 0: 15 -> 16 is inside row 0: step_x.
  ASSERT_TRUE(cr.same_row(15, 16));
  cr.step_x(m.cell[0], 0, +1);
  m.cell[0][0] = 16;
  ASSERT_TRUE(check_layout(cr, m, false));
  // id 1: 16 -> 17 crosses into row 1 (last local cell of row 0 -> first of row 1).
  ASSERT_FALSE(cr.same_row(16, 17));
  move_to(1, Int3(17, 0, 0));
  ASSERT_TRUE(check_layout(cr, m, false));
  EXPECT_EQ(cr.count(0), 3u);
  EXPECT_EQ(cr.count(1), 3u);
  // id 2: 17 -> 18 inside row 1.
  cr.step_x(m.cell[2], 2, +1);
  m.cell[2][0] = 18;
  ASSERT_TRUE(check_layout(cr, m, false));
  // id 1: back 17 -> 16 crosses into row 0.
  ASSERT_FALSE(cr.same_row(17, 16));
  move_to(1, Int3(16, 0, 0));
  ASSERT_TRUE(check_layout(cr, m, false));
  EXPECT_EQ(cr.count(0), 4u);
  EXPECT_EQ(cr.count(1), 2u);
  // x wrap of id 3: 32 (row 1) -> 0 (row 0); of id 4: 0 (row 0) -> 32 (row 1).
  move_to(3, Int3(0, 0, 0));
  ASSERT_TRUE(check_layout(cr, m, false));
  move_to(4, Int3(32, 0, 0));
  ASSERT_TRUE(check_layout(cr, m, false));
  EXPECT_EQ(cr.count(0), 4u);
  EXPECT_EQ(cr.count(1), 2u);
  // id 3: walk 0 -> 16 by step_x (all inside row 0), id 2: 18 -> 32 (inside row 1), id 4: 32 ->
  // 17 (inside row 1), checking after every step.
  for (std::int32_t x = 0; x < 16; ++x) {
    ASSERT_TRUE(cr.same_row(x, x + 1));
    cr.step_x(m.cell[3], 3, +1);
    m.cell[3][0] = x + 1;
    ASSERT_TRUE(check_layout(cr, m, false)) << "id 3 at x " << x + 1;
  }
  for (std::int32_t x = 18; x < 32; ++x) {
    cr.step_x(m.cell[2], 2, +1);
    m.cell[2][0] = x + 1;
    ASSERT_TRUE(check_layout(cr, m, false)) << "id 2 at x " << x + 1;
  }
  for (std::int32_t x = 32; x > 17; --x) {
    cr.step_x(m.cell[4], 4, -1);
    m.cell[4][0] = x - 1;
    ASSERT_TRUE(check_layout(cr, m, false)) << "id 4 at x " << x - 1;
  }
  // Row 1 now holds ids 4 (@17) and 2 (@32): its last real local cell is 15, local 16 is empty.
  EXPECT_EQ(cr.begin(1, 16), cr.begin(1, 17));
  EXPECT_EQ(cr.begin(1, 15) + 1, cr.begin(1, 16));
  EXPECT_EQ(cr.data()[cr.begin(1, 15)].id, 2);
  EXPECT_EQ(cr.data()[cr.begin(1, 0)].id, 4);

  // Empty row 0 completely (ids 0, 1, 3, 5 at x 16), then refill across both rows.
  for (const std::size_t id : {0u, 1u, 3u, 5u})
    move_to(id, Int3(17 + static_cast<std::int32_t>(id), 0, 0));
  ASSERT_TRUE(check_layout(cr, m, false));
  EXPECT_EQ(cr.count(0), 0u);
  for (std::int32_t l = 0; l <= cr.cells_per_row(); ++l) EXPECT_EQ(cr.begin(0, l), 0u);
  for (std::size_t id = 0; id < 6; ++id)
    move_to(id, Int3(static_cast<std::int32_t>(id * 7 % 33), 0, 0));
  EXPECT_TRUE(check_layout(cr, m, false));
}

// ---------------------------------------------------------------------------------------------
// 2. Long random operation sequences against the reference model.

struct RunStats {
  std::size_t steps = 0, crossings = 0, wraps = 0, moves = 0, row_moves = 0, grows = 0;
  std::int64_t compactions = 0;
  std::vector<std::int32_t> final_slots;  ///< slot_of(id) at the end (for determinism checks)
};

/// Runs `ops` random operations on a store built from a random model; returns the stats. An x
/// step is done as the engine does it: step_x inside a row, remove + insert when it crosses into
/// the next chunk's row or wraps periodically. A phase in the middle crowds one row (the middle
/// chunk of the middle line) with most particles, which must make the store grow.
void random_sequence(std::uint64_t seed, const Int3& nc, std::size_t n, std::size_t ops, bool crowd,
                     RunStats& st) {
  std::mt19937_64 rng(seed);
  const Geometry g(nc);
  Model m = random_model(rng, nc, n);
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  ASSERT_TRUE(check_geometry(cr, nc));
  ASSERT_TRUE(check_layout(cr, m, true));

  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::uniform_int_distribution<int> op_kind(0, 9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<std::int32_t> ux(0, nc[0] - 1);
  // The row to crowd: x cells [hot_x0, hot_x1] of line (nc[1] / 2, nc[2] / 2).
  const std::int32_t hot_chunk = g.nchunk / 2;
  const std::int32_t hot_x0 = hot_chunk * g.w;
  const std::int32_t hot_x1 = std::min(nc[0], hot_x0 + g.w) - 1;
  std::uniform_int_distribution<std::int32_t> uhot(hot_x0, hot_x1);
  const std::size_t hot_row = g.row(hot_x0, nc[1] / 2, nc[2] / 2);
  const std::size_t crowd_begin = ops / 3, crowd_end = ops / 2;

  // Moves id to cell `to` by remove + insert, checking and refreshing the payload on the way.
  auto move_to = [&](std::size_t id, const Int3& to, std::size_t op) {
    const std::int64_t changes_before = cr.layout_changes();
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
    if (cr.layout_changes() != changes_before) {
      ++st.grows;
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
      // Crowding phase: pull particles into the hot row (at a random x cell of it).
      move_to(id, Int3(uhot(rng), nc[1] / 2, nc[2] / 2), op);
      ++st.moves;
    } else if (kind < 5) {
      // x step to the neighbour cell, periodic in x.
      const int dir = (rng() & 1U) ? +1 : -1;
      const std::int32_t nx = c[0] + dir;
      if (nx >= 0 && nx < nc[0] && cr.same_row(c[0], nx)) {
        cr.step_x(c, id, dir);
        m.cell[id][0] = nx;
        ++st.steps;
      } else if (nx >= 0 && nx < nc[0]) {
        // Into the neighbouring chunk: another row.
        EXPECT_NE(cr.row(c), cr.row(nx, c[1], c[2])) << "op " << op;
        Int3 to = c;
        to[0] = nx;
        move_to(id, to, op);
        ++st.crossings;
      } else {
        Int3 to = c;
        to[0] = (nx + nc[0]) % nc[0];
        move_to(id, to, op);
        ++st.wraps;
      }
    } else if (kind < 7) {
      // x wrap (periodic in x): from the first to the last x cell or back; else any x cell of
      // the same line (possibly in another chunk).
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
      for (const auto& cc : m.cell) in_hot += (g.row(cc) == hot_row) ? 1 : 0;
      EXPECT_GT(in_hot, cap0) << "test setup: the hot row did not exceed the initial capacity";
      EXPECT_GT(cr.capacity(), cap0);
      EXPECT_EQ(cr.count(hot_row), in_hot);
      ASSERT_TRUE(check_layout(cr, m, false)) << "after crowding phase";
    }
  }
  ASSERT_TRUE(check_layout(cr, m, false)) << "at end";
  st.compactions = cr.compactions();
  st.final_slots.resize(n);
  for (std::size_t id = 0; id < n; ++id) st.final_slots[id] = cr.slot_of(id);
}

TEST(CellRows, RandomSequenceMatchesModel) {
  RunStats st;
  random_sequence(0xC0FFEEULL, Int3(7, 5, 6), 500, 200000, /*crowd=*/true, st);
  // The sequence really exercised every kind of operation.
  EXPECT_GT(st.steps, 10000u);
  EXPECT_GT(st.wraps, 1000u);
  EXPECT_GT(st.row_moves, 10000u);
  EXPECT_GE(st.grows, 1u);
  EXPECT_GE(st.compactions, 1);  // the crowding uses up the reserve: rows are laid out afresh
  EXPECT_LT(static_cast<std::size_t>(st.compactions), st.grows);  // most grows are row moves
  EXPECT_EQ(st.crossings, 0u);  // a single row per line: no chunk boundary
}

// Capacities follow the rows' populations: rows filled three times as much as the others (as
// an FCC lattice fills them) do not make every row that large.
TEST(CellRows, CapacitiesFollowTheRowPopulations) {
  const Int3 nc(8, 8, 8);  // one row per line, 64 rows
  Model m;
  m.nc = nc;
  std::mt19937_64 rng(17);
  std::uniform_int_distribution<std::int32_t> ux(0, nc[0] - 1);
  for (std::int32_t cz = 0; cz < nc[2]; ++cz)
    for (std::int32_t cy = 0; cy < nc[1]; ++cy) {
      const int per_row = (cy % 2 == 0) ? 60 : 20;
      for (int k = 0; k < per_row; ++k) {
        m.cell.push_back(Int3(ux(rng), cy, cz));
        HotSlot h;
        h.x = Vec3(static_cast<double>(m.data.size()), 0.0, 0.0);
        h.id = static_cast<std::int32_t>(m.data.size());
        m.data.push_back(h);
      }
    }
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  ASSERT_TRUE(check_layout(cr, m, true));
  const double n = static_cast<double>(m.cell.size());
  // slack(60) = 2 + 7 = 9, slack(20) = 2 + 4 = 6: 69 + 26 slots per two rows of 80.
  EXPECT_EQ(cr.slot_count(), static_cast<std::size_t>(32 * 69 + 32 * 26));
  EXPECT_LT(static_cast<double>(cr.slot_count()), 1.2 * n);  // a common capacity: 1.9 n
}

TEST(CellRows, RandomSequenceFourXCells) {
  RunStats st;
  random_sequence(0xBADC0DEULL, Int3(4, 3, 2), 500, 50000, /*crowd=*/true, st);
  EXPECT_GT(st.steps, 1000u);
  EXPECT_GT(st.wraps, 1000u);
  EXPECT_GE(st.grows, 1u);
}

TEST(CellRows, RandomSequenceChunked70) {
  // 3 rows of 24 x cells per line (the last has 22 real cells): x steps cross chunk boundaries
  // at 23|24 and 47|48 and wrap 69|0 (also a row change).
  RunStats st;
  random_sequence(0x70C4ULL, Int3(70, 3, 2), 600, 150000, /*crowd=*/true, st);
  EXPECT_GT(st.steps, 20000u);
  EXPECT_GT(st.crossings, 500u);
  EXPECT_GT(st.wraps, 300u);
  EXPECT_GT(st.row_moves, 10000u);
  EXPECT_GE(st.grows, 1u);
}

TEST(CellRows, RandomSequenceChunked33) {
  // 2 rows per line (17 and 16 cells); the hot row is the short last one.
  RunStats st;
  random_sequence(0x33C4ULL, Int3(33, 2, 2), 400, 100000, /*crowd=*/true, st);
  EXPECT_GT(st.steps, 10000u);
  EXPECT_GT(st.crossings, 500u);
  EXPECT_GT(st.wraps, 500u);
  EXPECT_GE(st.grows, 1u);
}

TEST(CellRows, RandomSequenceIsDeterministic) {
  // Same seed, same operations: identical final layouts (what a restart relies on).
  RunStats a, b;
  random_sequence(0xD373ULL, Int3(70, 3, 2), 300, 20000, /*crowd=*/true, a);
  random_sequence(0xD373ULL, Int3(70, 3, 2), 300, 20000, /*crowd=*/true, b);
  ASSERT_FALSE(a.final_slots.empty());
  EXPECT_EQ(a.final_slots, b.final_slots);
  EXPECT_EQ(a.grows, b.grows);
}

TEST(CellRows, RandomSequenceDegenerateGrids) {
  // nc[0] = 1 (no step_x possible, a "wrap" re-inserts into the same cell), nc[0] = 2 (every
  // cell is a wrap cell), a single row, and chunking edge cases: exactly one full row (32),
  // two full rows (64), three rows with a short last one (65) and a single chunked line (33).
  for (const Int3& nc : {Int3(1, 3, 2), Int3(2, 2, 2), Int3(5, 1, 1), Int3(32, 2, 1),
                         Int3(64, 1, 2), Int3(65, 2, 1), Int3(33, 1, 1)}) {
    RunStats st;
    random_sequence(0x5EEDULL + static_cast<std::uint64_t>(nc[0]), nc, 150, 20000,
                    /*crowd=*/Geometry(nc).rows() > 1, st);
    if (::testing::Test::HasFatalFailure()) FAIL() << "nc=" << cell_str(nc);
    if (nc[0] > CellRows::kMaxRowCells) {
      EXPECT_GT(st.crossings, 0u) << "nc=" << cell_str(nc);
    }
  }
}

// A store rebuilt from another's slot order and layout() is the same store, slot for slot, and
// stays the same through the row moves and compactions that follow.
TEST(CellRows, RebuildFromLayoutReproducesTheStoreAndItsGrowth) {
  std::mt19937_64 rng(2024);
  const Int3 nc(7, 5, 6);
  Model m = random_model(rng, nc, 500);
  CellRows a;
  a.build(nc, m.cell, build_input(m));
  const Int3 hot(3, 2, 2);
  std::size_t next = 0;
  auto crowd_one = [&](CellRows& cr, std::size_t id) {
    const HotSlot s = cr.remove(m.cell[id], id);
    cr.insert(hot, s);
  };
  // Crowd the hot cell until a row has moved.
  while (a.layout_changes() == 0) {
    crowd_one(a, next);
    m.cell[next] = hot;
    ++next;
  }
  std::vector<HotSlot> data(m.cell.size());
  for (std::size_t id = 0; id < data.size(); ++id) data[id] = a.at(id);
  const std::vector<std::int32_t> seq = a.slot_order();
  const std::vector<std::int64_t> layout = a.layout();
  CellRows b;
  b.build(nc, m.cell, data, &seq, &layout);
  ASSERT_TRUE(check_layout(b, m, false));
  ASSERT_EQ(b.layout(), layout);
  for (std::size_t id = 0; id < data.size(); ++id) ASSERT_EQ(b.slot_of(id), a.slot_of(id));
  // The same operations on both, through at least one compaction.
  const std::int64_t compactions = a.compactions();
  while (a.compactions() == compactions && next < m.cell.size()) {
    const Int3 from = m.cell[next];
    crowd_one(a, next);
    const HotSlot s = b.remove(from, next);
    b.insert(hot, s);
    m.cell[next] = hot;
    ++next;
    ASSERT_EQ(b.layout(), a.layout()) << "after " << next << " moves";
  }
  EXPECT_GT(a.compactions(), compactions);
  ASSERT_TRUE(check_layout(b, m, false));
  for (std::size_t id = 0; id < data.size(); ++id) EXPECT_EQ(b.slot_of(id), a.slot_of(id));
  // A layout that does not fit the populations is refused.
  std::vector<std::int64_t> bad = layout;
  bad[3] = 0;  // row 0 with no slots
  CellRows c;
  std::vector<std::int32_t> seq2 = b.slot_order();
  EXPECT_THROW(c.build(nc, m.cell, data, &seq2, &bad), std::invalid_argument);
}

// Particles that start in one row and spread over all rows need more slack in total than the
// store reserved at its build: a compaction then moves it to a larger allocation.
TEST(CellRows, SpreadingOutGrowsTheStoreBeyondItsReserve) {
  std::mt19937_64 rng(77);
  const Int3 nc(7, 10, 12);  // 120 rows: about 4 particles each once spread out
  Model m = random_model(rng, nc, 500);
  for (auto& c : m.cell) c = Int3(2, 1, 1);
  CellRows cr;
  cr.build(nc, m.cell, build_input(m));
  const std::int64_t reserve0 = cr.layout()[0];
  for (std::size_t id = 0; id < m.cell.size(); ++id) {
    const Int3 to = random_cell(rng, nc);
    const HotSlot s = cr.remove(m.cell[id], id);
    cr.insert(to, s);
    m.cell[id] = to;
  }
  ASSERT_TRUE(check_layout(cr, m, false));
  EXPECT_GE(cr.compactions(), 1);
  EXPECT_GT(cr.layout()[0], reserve0);
}

}  // namespace

namespace granular::edmd {
namespace {

// Cell starts are 16-bit: a layout that would need a row of more than 32767 slots must be
// refused (std::length_error) instead of wrapping the offsets.
TEST(CellRows, RefusesRowsBeyondSixteenBitOffsets) {
  const core::Int3 nc(4, 4, 4);
  for (const std::size_t n : {std::size_t{20000}, std::size_t{40000}}) {
    const std::vector<core::Int3> cells(n, core::Int3(1, 2, 3));
    CellRows rows;
    if (n == 20000) {  // 20000 + 143 slack slots still fit
      EXPECT_NO_THROW(rows.build(nc, cells, std::vector<HotSlot>(n)));
      EXPECT_EQ(rows.count(rows.row(core::Int3(1, 2, 3))), n);
    } else {
      EXPECT_THROW(rows.build(nc, cells, std::vector<HotSlot>(n)), std::length_error);
    }
  }
}

}  // namespace
}  // namespace granular::edmd
