#pragma once
/// @file cell_rows.hpp
/// Cell-ordered storage of the event-driven engine's hot particle data.
///
/// The cell grid has nc[0] x nc[1] x nc[2] cells. A "row" is a line of up to kMaxRowCells
/// consecutive x cells with the same (y, z) cell (long lines are cut into equal chunks). Each row
/// owns `capacity(r)` consecutive slots, and inside a row the particles are kept grouped by x
/// cell: local cell l occupies the slots [begin(r, l), begin(r, l + 1)). So the 3 x-adjacent
/// cells that a collision prediction scans in one row are one contiguous run of slots (two or
/// three runs where the line wraps or a chunk ends), which is what makes the scan cache-friendly
/// and lets it run without branching on linked-list pointers.
///
/// Costs: a move to the x-neighbour cell in the same row is one swap (O(1)); a move between
/// rows (y or z transit, an x wrap, or an x step into the next chunk) shifts at most one
/// particle per later cell of the two rows (O(kMaxRowCells)).
///
/// Capacities are per row: a build gives each row its population plus a slack (slack()), so
/// the store holds about 1.3 slots per particle for rows of 20 (phi = 0.4), and a reserve of a
/// tenth, however unevenly the rows are filled (an FCC lattice fills some rows three times as
/// much as others; with the fullest row's capacity for all rows that took 3.8 slots per
/// particle). A row that runs out of slots moves to the end of the store with half as many
/// slots again; when the store's reserve for such moves is used up, all rows are laid out
/// afresh (compact()). All operations are deterministic, and neither a move nor a compaction
/// changes the order inside a row, so the order of the candidates that a prediction scans, and
/// hence the trajectory, does not depend on the capacities: a restart rebuilt with the same
/// order inside every row (build() with `sequence`) continues the same trajectory.
///
/// Each slot is one 64-byte record (array of structures): runs are short (about 2.5 particles
/// per 3 cells at phi = 0.4), so one cache line per candidate beats seven column streams.
///
/// Particles are named by a stable id (0..n-1); `slot_of(id)` locates them.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sim/core/vec.hpp"

namespace granular::edmd {

/// Hot data of one particle: position at its local time, velocity, local time, id (64 bytes).
struct alignas(64) HotSlot {
  core::Vec3 x = core::Vec3::Zero();
  core::Vec3 v = core::Vec3::Zero();
  double t = 0.0;
  std::int32_t id = -1;
};

class CellRows {
 public:
  /// Longest row, in cells: bounds the shifts of a row change (large boxes are chunked).
  static constexpr std::int32_t kMaxRowCells = 32;
  /// Slot offsets inside a row are 16-bit: the starts of the 9 rows a prediction reads then stay
  /// in the first-level cache (a row never holds 32767 particles; grow() checks).
  using Start = std::int16_t;

  /// Lays out particles: `cells[id]` is particle id's cell, `data[id]` its hot data (data[id].id
  /// is set to id). Within a cell particles are ordered by id, or, when `sequence` is given (a
  /// permutation of the ids), in the order of `sequence`: a store rebuilt with the ids in the
  /// slot order of another store (slot_order()) has the same order inside every row, which is
  /// how an exact restart reproduces a running engine.
  /// With `layout` (layout() of that store), the rows also get its slot ranges and reserve, so
  /// that the rebuilt store grows and compacts as the original would (slot indices included).
  template <class Cells = std::vector<core::Int3>>
  void build(const core::Int3& nc, const Cells& cells, std::vector<HotSlot> data,
             const std::vector<std::int32_t>* sequence = nullptr,
             const std::vector<std::int64_t>* layout = nullptr) {
    build_from(
        nc, cells, [&data](std::size_t id) { return data[id]; }, sequence, layout);
  }
  /// The same with the hot data of particle id given by `hot_of(id)` (a HotSlot), so that the
  /// caller needs no array of them beside the store.
  /// `cells` is any random-access container whose elements convert to core::Int3.
  template <class Cells, class HotOf>
  void build_from(const core::Int3& nc, const Cells& cells, HotOf&& hot_of,
                  const std::vector<std::int32_t>* sequence = nullptr,
                  const std::vector<std::int64_t>* layout = nullptr) {
    nc_ = nc;
    nchunk_ = (nc_[0] + kMaxRowCells - 1) / kMaxRowCells;
    if (nchunk_ < 1) nchunk_ = 1;
    w_ = (nc_[0] + nchunk_ - 1) / nchunk_;
    chunk_of_.resize(static_cast<std::size_t>(std::max(nc_[0], 0)));
    local_of_.resize(chunk_of_.size());
    for (std::int32_t cx = 0; cx < nc_[0]; ++cx) {
      chunk_of_[static_cast<std::size_t>(cx)] = cx / w_;
      local_of_[static_cast<std::size_t>(cx)] = cx % w_;
    }
    stride_ = static_cast<std::size_t>(w_) + 1;
    const std::size_t rows = static_cast<std::size_t>(nc_[1]) * static_cast<std::size_t>(nc_[2]) *
                             static_cast<std::size_t>(nchunk_);
    const std::size_t n = cells.size();
    std::vector<std::int32_t> order(n);
    std::vector<std::size_t> count(rows, 0);
    {
      std::vector<std::size_t> key(n);
      for (std::size_t i = 0; i < n; ++i) {
        key[i] = row(cells[i]) * stride_ + static_cast<std::size_t>(local(cells[i][0]));
        ++count[row(cells[i])];
      }
      if (sequence != nullptr && sequence->size() == n) {
        order = *sequence;
      } else {
        std::iota(order.begin(), order.end(), 0);
      }
      std::stable_sort(order.begin(), order.end(),
                       [&](std::int32_t a, std::int32_t b) { return key[a] < key[b]; });
    }
    // Free the old store before the new one is allocated (the build is a memory peak).
    std::vector<HotSlot>().swap(slots_);
    if (layout != nullptr) {
      adopt_layout(*layout, count);
    } else {
      lay_out(count);
    }
    start_.assign(rows * stride_, 0);
    slot_.assign(n, -1);
    // start_ holds, per row, the first slot of each x cell (relative to the row's base).
    std::vector<std::int32_t> fill(rows, 0);
    for (const std::int32_t id : order) {
      const core::Int3& c = cells[static_cast<std::size_t>(id)];
      const std::size_t r = row(c);
      for (std::int32_t k = local(c[0]) + 1; k <= w_; ++k)
        ++start_[r * stride_ + static_cast<std::size_t>(k)];
      HotSlot s = hot_of(static_cast<std::size_t>(id));
      s.id = id;
      place(base_[r] + static_cast<std::size_t>(fill[r]++), s);
    }
  }

  /// Row holding cell c, and the row holding x cell cx of the line (cy, cz).
  [[nodiscard]] std::size_t row(const core::Int3& c) const { return row(c[0], c[1], c[2]); }
  [[nodiscard]] std::size_t row(std::int32_t cx, std::int32_t cy, std::int32_t cz) const {
    return (static_cast<std::size_t>(cz) * static_cast<std::size_t>(nc_[1]) +
            static_cast<std::size_t>(cy)) *
               static_cast<std::size_t>(nchunk_) +
           static_cast<std::size_t>(chunk_of_[static_cast<std::size_t>(cx)]);
  }
  /// Position of x cell cx inside its row (0 .. cells_per_row() - 1).
  [[nodiscard]] std::int32_t local(std::int32_t cx) const {
    return local_of_[static_cast<std::size_t>(cx)];
  }
  /// True when x cells a and b are in the same row of their line.
  [[nodiscard]] bool same_row(std::int32_t a, std::int32_t b) const {
    return chunk_of_[static_cast<std::size_t>(a)] == chunk_of_[static_cast<std::size_t>(b)];
  }
  [[nodiscard]] std::int32_t cells_per_row() const { return w_; }
  /// First slot (absolute index) of local cell l of row r; l = cells_per_row() gives the end.
  [[nodiscard]] std::size_t begin(std::size_t r, std::int32_t l) const {
    return base_[r] + static_cast<std::size_t>(start_[r * stride_ + static_cast<std::size_t>(l)]);
  }
  /// First slot of row r, and the row's per-cell starts (relative to it, indexed by local
  /// cell; cells_per_row() + 1 entries).
  [[nodiscard]] std::size_t base(std::size_t r) const { return base_[r]; }
  [[nodiscard]] const Start* starts(std::size_t r) const { return &start_[r * stride_]; }
  [[nodiscard]] std::size_t count(std::size_t r) const {
    return static_cast<std::size_t>(start_[r * stride_ + static_cast<std::size_t>(w_)]);
  }
  /// Slots of row r ([base(r), base(r) + capacity(r)) belong to it alone).
  [[nodiscard]] std::size_t capacity(std::size_t r) const { return cap_[r]; }

  [[nodiscard]] const HotSlot* data() const { return slots_.data(); }
  [[nodiscard]] HotSlot& at(std::size_t id) { return slots_[static_cast<std::size_t>(slot_[id])]; }
  [[nodiscard]] const HotSlot& at(std::size_t id) const {
    return slots_[static_cast<std::size_t>(slot_[id])];
  }
  [[nodiscard]] std::int32_t slot_of(std::size_t id) const { return slot_[id]; }
  /// The ids in slot order (row by row, cell by cell), for build(..., &sequence, &layout()).
  [[nodiscard]] std::vector<std::int32_t> slot_order() const {
    std::vector<std::int32_t> ids(slot_.size());
    std::iota(ids.begin(), ids.end(), 0);
    std::sort(ids.begin(), ids.end(), [&](std::int32_t a, std::int32_t b) {
      return slot_[static_cast<std::size_t>(a)] < slot_[static_cast<std::size_t>(b)];
    });
    return ids;
  }
  /// The slot ranges of the rows and the reserve, for build(): {reserve, slot_count, then per
  /// row its base and capacity}.
  [[nodiscard]] std::vector<std::int64_t> layout() const {
    std::vector<std::int64_t> out;
    out.reserve(2 + 2 * cap_.size());
    out.push_back(static_cast<std::int64_t>(limit_));
    out.push_back(static_cast<std::int64_t>(slots_.size()));
    for (std::size_t r = 0; r < cap_.size(); ++r) {
      out.push_back(static_cast<std::int64_t>(base_[r]));
      out.push_back(cap_[r]);
    }
    return out;
  }
  /// The largest row capacity.
  [[nodiscard]] std::size_t capacity() const {
    return cap_.empty() ? 0 : *std::max_element(cap_.begin(), cap_.end());
  }
  /// All slots of all rows, the unused ones included (the largest slot index plus one).
  [[nodiscard]] std::size_t slot_count() const { return slots_.size(); }
  /// Row moves and compactions since the build (each changes slot indices, never the order
  /// inside a row).
  [[nodiscard]] std::int64_t layout_changes() const { return layout_changes_; }
  /// Of those, the compactions (all rows laid out afresh).
  [[nodiscard]] std::int64_t compactions() const { return compactions_; }
  [[nodiscard]] std::size_t memory_bytes() const {
    return slots_.capacity() * sizeof(HotSlot) + start_.capacity() * sizeof(Start) +
           slot_.capacity() * sizeof(std::int32_t) + base_.capacity() * sizeof(std::size_t) +
           cap_.capacity() * sizeof(std::int32_t);
  }

  /// Moves particle `id` from cell c to its x neighbour c[0] + dir (dir = +-1), which must
  /// exist in the same row (no wrap, same_row()): one swap at the boundary of the two cells.
  void step_x(const core::Int3& c, std::size_t id, int dir) {
    const std::size_t r = row(c);
    const std::size_t base = base_[r];
    Start* st = &start_[r * stride_];
    const std::int32_t l = local(c[0]);
    assert(c[0] + dir >= 0 && c[0] + dir < nc_[0] && same_row(c[0], c[0] + dir));
    const auto p = static_cast<std::size_t>(slot_[id]);
    if (dir > 0) {
      const std::size_t last = base + static_cast<std::size_t>(st[l + 1] - 1);
      swap(p, last);
      --st[l + 1];
    } else {
      const std::size_t first = base + static_cast<std::size_t>(st[l]);
      swap(p, first);
      ++st[l];
    }
  }

  /// Removes particle `id` (in cell c) and returns its data: the hole moves to the row's end,
  /// each later non-empty cell handing its last particle to the hole in front of it.
  HotSlot remove(const core::Int3& c, std::size_t id) {
    const std::size_t r = row(c);
    const std::size_t base = base_[r];
    Start* st = &start_[r * stride_];
    const HotSlot out = at(id);
    const std::int32_t l = local(c[0]);
    std::int32_t hole = slot_[id] - static_cast<std::int32_t>(base);
    const std::int32_t last = st[l + 1] - 1;
    if (hole != last)
      move(base + static_cast<std::size_t>(last), base + static_cast<std::size_t>(hole));
    hole = last;
    for (std::int32_t k = l + 1; k < w_; ++k) {
      const std::int32_t end = st[k + 1];
      if (st[k] < end) {
        const std::int32_t tail = end - 1;
        if (tail != hole)
          move(base + static_cast<std::size_t>(tail), base + static_cast<std::size_t>(hole));
        hole = tail;
      }
      --st[k];
    }
    --st[w_];
    slot_[id] = -1;
    return out;
  }

  /// Inserts particle s.id into cell c: each later non-empty cell hands its first particle to
  /// the free slot after its end, which opens a slot at the end of cell c.
  void insert(const core::Int3& c, const HotSlot& s) {
    const std::size_t r = row(c);
    if (count(r) == static_cast<std::size_t>(cap_[r])) grow(r);
    const std::size_t base = base_[r];
    Start* st = &start_[r * stride_];
    std::int32_t free = st[w_];
    ++st[w_];
    for (std::int32_t k = w_ - 1; k > local(c[0]); --k) {
      const std::int32_t first = st[k];
      if (first < free) {
        move(base + static_cast<std::size_t>(first), base + static_cast<std::size_t>(free));
        free = first;
      }
      st[k] = first + 1;
    }
    place(base + static_cast<std::size_t>(free), s);
  }

 private:
  void place(std::size_t k, const HotSlot& s) {
    slots_[k] = s;
    slot_[static_cast<std::size_t>(s.id)] = static_cast<std::int32_t>(k);
  }
  void move(std::size_t from, std::size_t to) { place(to, slots_[from]); }
  void swap(std::size_t a, std::size_t b) {
    if (a == b) return;
    const HotSlot t = slots_[a];
    move(b, a);
    place(b, t);
  }

  /// Spare slots a build or compaction gives a row of `count` particles: about one standard
  /// deviation of a Poisson population, and at least 2. (Two standard deviations and at least
  /// 4 took 0.3 slots per particle more at the same speed.)
  static std::size_t slack(std::size_t count) {
    return 2 + static_cast<std::size_t>(std::sqrt(static_cast<double>(count)));
  }

  /// Sets base_ and cap_ for rows of populations `count` (each row count + slack) and
  /// allocates the slots (allocate()).
  void lay_out(const std::vector<std::size_t>& count) {
    std::vector<std::size_t> caps(count.size());
    for (std::size_t r = 0; r < count.size(); ++r) caps[r] = count[r] + slack(count[r]);
    allocate(caps);
  }

  /// Gives the rows the capacities `caps`, one after another from slot 0, and allocates the
  /// slots (none in use) with a reserve of about a tenth for rows that outgrow their capacity
  /// (grow()).
  void allocate(const std::vector<std::size_t>& caps) {
    base_.assign(caps.size(), 0);
    cap_.assign(caps.size(), 0);
    std::size_t total = 0;
    for (std::size_t r = 0; r < caps.size(); ++r) {
      check_capacity(caps[r]);
      base_[r] = total;
      cap_[r] = static_cast<std::int32_t>(caps[r]);
      total += caps[r];
    }
    limit_ = total + total / 10 + 64;
    slots_.reserve(limit_);
    slots_.assign(total, HotSlot{});
  }

  /// Takes the slot ranges of layout() for rows of populations `count`; std::invalid_argument
  /// when they do not fit them (a row too small, ranges outside the store or overlapping).
  void adopt_layout(const std::vector<std::int64_t>& layout,
                    const std::vector<std::size_t>& count) {
    const std::size_t rows = count.size();
    auto bad = [](const std::string& why) {
      throw std::invalid_argument("CellRows: the stored layout " + why);
    };
    if (layout.size() != 2 + 2 * rows) bad("does not have the grid's number of rows");
    const std::int64_t reserve = layout[0], size = layout[1];
    if (size < 0 || reserve < size) bad("has an invalid store size");
    base_.assign(rows, 0);
    cap_.assign(rows, 0);
    std::vector<std::pair<std::int64_t, std::int64_t>> ranges(rows);
    for (std::size_t r = 0; r < rows; ++r) {
      const std::int64_t b = layout[2 + 2 * r], c = layout[3 + 2 * r];
      if (b < 0 || c < static_cast<std::int64_t>(count[r]) || c > size || b > size - c)
        bad("does not hold row " + std::to_string(r));
      check_capacity(static_cast<std::size_t>(c));
      base_[r] = static_cast<std::size_t>(b);
      cap_[r] = static_cast<std::int32_t>(c);
      ranges[r] = {b, b + c};
    }
    std::sort(ranges.begin(), ranges.end());
    for (std::size_t r = 1; r < rows; ++r)
      if (ranges[r].first < ranges[r - 1].second) bad("has overlapping rows");
    limit_ = static_cast<std::size_t>(reserve);
    slots_.reserve(limit_);
    slots_.assign(static_cast<std::size_t>(size), HotSlot{});
  }

  /// Gives row r more slots: it moves to the end of the store with half as many again, in the
  /// reserve; when the reserve is used up, every row gets its population plus slack afresh
  /// (and row r at least its grown capacity).
  void grow(std::size_t r) {
    ++layout_changes_;
    const std::size_t cap =
        static_cast<std::size_t>(cap_[r]) + static_cast<std::size_t>(cap_[r]) / 2 + 4;
    check_capacity(cap);
    const std::size_t to = slots_.size();
    if (to + cap <= limit_) {
      slots_.resize(to + cap);  // within the reserve: no reallocation
      for (std::size_t k = 0; k < count(r); ++k) move(base_[r] + k, to + k);
      base_[r] = to;
      cap_[r] = static_cast<std::int32_t>(cap);
      return;
    }
    compact(r, cap);
  }

  /// Lays all rows out afresh, each with its population plus slack (row `wide` with at least
  /// `wide_cap`), keeping the order inside rows. In place when the store's reserve holds the
  /// new layout (no second copy of the store at any moment): the rows are first packed without
  /// gaps in the order of their slots, then spread out to their new capacities from the last
  /// one backwards, so that no move overwrites a slot still to be moved.
  void compact(std::size_t wide, std::size_t wide_cap) {
    ++compactions_;
    const std::size_t rows = cap_.size();
    std::vector<std::size_t> cap(rows);
    std::size_t total = 0;
    for (std::size_t r = 0; r < rows; ++r) {
      cap[r] = count(r) + slack(count(r));
      if (r == wide) cap[r] = std::max(cap[r], wide_cap);
      check_capacity(cap[r]);
      total += cap[r];
    }
    if (total > limit_) {  // a larger store: lay it out anew in a new allocation
      std::vector<HotSlot> old;
      old.swap(slots_);
      const std::vector<std::size_t> old_base = base_;
      allocate(cap);
      for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t k = 0; k < count(r); ++k) place(base_[r] + k, old[old_base[r] + k]);
      return;
    }
    std::vector<std::size_t> order(rows);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return base_[a] < base_[b]; });
    std::size_t at = 0;  // 1. pack: every row moves to a lower slot or stays
    for (const std::size_t r : order) {
      const std::size_t m = count(r);
      if (base_[r] != at)
        for (std::size_t k = 0; k < m; ++k) move(base_[r] + k, at + k);
      base_[r] = at;
      at += m;
    }
    if (total > slots_.size()) slots_.resize(total);  // within the reserve
    std::vector<std::size_t> dest(rows);
    at = 0;
    for (const std::size_t r : order) {
      dest[r] = at;
      at += cap[r];
    }
    for (auto it = order.rbegin(); it != order.rend(); ++it) {  // 2. spread: moves go up
      const std::size_t r = *it;
      if (dest[r] != base_[r])
        for (std::size_t k = count(r); k-- > 0;) move(base_[r] + k, dest[r] + k);
      base_[r] = dest[r];
      cap_[r] = static_cast<std::int32_t>(cap[r]);
    }
    slots_.resize(total);
  }

  static void check_capacity(std::size_t cap) {
    if (cap > static_cast<std::size_t>(std::numeric_limits<Start>::max()))
      throw std::length_error("CellRows: a row would need more than 32767 slots");
  }

  core::Int3 nc_ = core::Int3::Zero();
  std::int32_t nchunk_ = 1;             ///< rows per line of x cells
  std::int32_t w_ = 1;                  ///< cells per row
  std::vector<std::int32_t> chunk_of_;  ///< row of each x cell within its line
  std::vector<std::int32_t> local_of_;  ///< position of each x cell within its row
  std::size_t stride_ = 1;
  std::vector<std::size_t> base_;  ///< per row: its first slot
  std::vector<std::int32_t> cap_;  ///< per row: its slots
  std::size_t limit_ = 0;  ///< slots the store may use without a new allocation (the reserve)
  std::int64_t layout_changes_ = 0;
  std::int64_t compactions_ = 0;
  std::vector<HotSlot> slots_;
  std::vector<Start> start_;  ///< per row: first slot of each cell, relative to the row's base
  std::vector<std::int32_t> slot_;
};

}  // namespace granular::edmd
