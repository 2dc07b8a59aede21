#pragma once
/// @file cell_rows.hpp
/// Cell-ordered storage of the event-driven engine's hot particle data.
///
/// The cell grid has nc[0] x nc[1] x nc[2] cells. A "row" is a line of up to kMaxRowCells
/// consecutive x cells with the same (y, z) cell (long lines are cut into equal chunks). Each row
/// owns `capacity()` consecutive slots, and inside a row the particles are kept grouped by x
/// cell: local cell l occupies the slots [begin(r, l), begin(r, l + 1)). So the 3 x-adjacent
/// cells that a collision prediction scans in one row are one contiguous run of slots (two or
/// three runs where the line wraps or a chunk ends), which is what makes the scan cache-friendly
/// and lets it run without branching on linked-list pointers.
///
/// Costs: a move to the x-neighbour cell in the same row is one swap (O(1)); a move between
/// rows (y or z transit, an x wrap, or an x step into the next chunk) shifts at most one
/// particle per later cell of the two rows (O(kMaxRowCells)). A row that runs out of slots makes
/// the whole store grow by half; all operations are deterministic, so a run and its restart hold
/// identical layouts.
///
/// Each slot is one 64-byte record (array of structures): runs are short (about 2.5 particles
/// per 3 cells at phi = 0.4), so one cache line per candidate beats seven column streams.
///
/// Particles are named by a stable id (0..n-1); `slot_of(id)` locates them.
#include <algorithm>
#include <cassert>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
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
  /// slot order of another store (slot_order()) and its capacity (`min_capacity`) holds the
  /// same layout, which is how an exact restart reproduces a running engine.
  void build(const core::Int3& nc, const std::vector<core::Int3>& cells, std::vector<HotSlot> data,
             const std::vector<std::int32_t>* sequence = nullptr, std::size_t min_capacity = 0) {
    build_from(nc, cells, [&data](std::size_t id) { return data[id]; }, sequence, min_capacity);
  }
  /// The same with the hot data of particle id given by `hot_of(id)` (a HotSlot), so that the
  /// caller needs no array of them beside the store.
  template <class HotOf>
  void build_from(const core::Int3& nc, const std::vector<core::Int3>& cells, HotOf&& hot_of,
                  const std::vector<std::int32_t>* sequence = nullptr,
                  std::size_t min_capacity = 0) {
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
    std::vector<std::size_t> key(n);
    std::vector<std::int32_t> count(rows, 0);
    for (std::size_t i = 0; i < n; ++i) {
      key[i] = row(cells[i]) * stride_ + static_cast<std::size_t>(local(cells[i][0]));
      ++count[row(cells[i])];
    }
    std::vector<std::int32_t> order(n);
    if (sequence != nullptr && sequence->size() == n) {
      order = *sequence;
    } else {
      std::iota(order.begin(), order.end(), 0);
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::int32_t a, std::int32_t b) { return key[a] < key[b]; });
    const std::int32_t most = count.empty() ? 0 : *std::max_element(count.begin(), count.end());
    cap_ = std::max(static_cast<std::size_t>(most + std::max(8, most / 4)), min_capacity);
    check_capacity(cap_);
    slots_.assign(rows * cap_, HotSlot{});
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
      place(r * cap_ + static_cast<std::size_t>(fill[r]++), s);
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
    return r * cap_ + static_cast<std::size_t>(start_[r * stride_ + static_cast<std::size_t>(l)]);
  }
  /// First slot of row r, and the row's per-cell starts (relative to it, indexed by local
  /// cell; cells_per_row() + 1 entries).
  [[nodiscard]] std::size_t base(std::size_t r) const { return r * cap_; }
  [[nodiscard]] const Start* starts(std::size_t r) const { return &start_[r * stride_]; }
  [[nodiscard]] std::size_t count(std::size_t r) const {
    return static_cast<std::size_t>(start_[r * stride_ + static_cast<std::size_t>(w_)]);
  }

  [[nodiscard]] const HotSlot* data() const { return slots_.data(); }
  [[nodiscard]] HotSlot& at(std::size_t id) { return slots_[static_cast<std::size_t>(slot_[id])]; }
  [[nodiscard]] const HotSlot& at(std::size_t id) const {
    return slots_[static_cast<std::size_t>(slot_[id])];
  }
  [[nodiscard]] std::int32_t slot_of(std::size_t id) const { return slot_[id]; }
  /// The ids in slot order (row by row, cell by cell), for build(..., &sequence, capacity()).
  [[nodiscard]] std::vector<std::int32_t> slot_order() const {
    std::vector<std::int32_t> ids(slot_.size());
    std::iota(ids.begin(), ids.end(), 0);
    std::sort(ids.begin(), ids.end(), [&](std::int32_t a, std::int32_t b) {
      return slot_[static_cast<std::size_t>(a)] < slot_[static_cast<std::size_t>(b)];
    });
    return ids;
  }
  [[nodiscard]] std::size_t capacity() const { return cap_; }
  /// All slots of all rows (the largest slot index plus one).
  [[nodiscard]] std::size_t slot_count() const { return slots_.size(); }
  [[nodiscard]] std::size_t memory_bytes() const {
    return slots_.capacity() * sizeof(HotSlot) + start_.capacity() * sizeof(Start) +
           slot_.capacity() * sizeof(std::int32_t);
  }

  /// Moves particle `id` from cell c to its x neighbour c[0] + dir (dir = +-1), which must
  /// exist in the same row (no wrap, same_row()): one swap at the boundary of the two cells.
  void step_x(const core::Int3& c, std::size_t id, int dir) {
    const std::size_t r = row(c);
    const std::size_t base = r * cap_;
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
    const std::size_t base = r * cap_;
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
    if (count(r) == cap_) grow();
    const std::size_t base = r * cap_;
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

  /// Grows every row's capacity by half (order inside rows is kept).
  void grow() {
    const std::size_t rows = start_.size() / stride_;
    const std::size_t cap = cap_ + cap_ / 2 + 8;
    check_capacity(cap);
    std::vector<HotSlot> next(rows * cap, HotSlot{});
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t k = 0; k < count(r); ++k) {
        next[r * cap + k] = slots_[r * cap_ + k];
        slot_[static_cast<std::size_t>(next[r * cap + k].id)] =
            static_cast<std::int32_t>(r * cap + k);
      }
    slots_ = std::move(next);
    cap_ = cap;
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
  std::size_t cap_ = 0;
  std::vector<HotSlot> slots_;
  std::vector<Start> start_;  ///< per row: first slot of each cell, relative to the row's base
  std::vector<std::int32_t> slot_;
};

}  // namespace granular::edmd
