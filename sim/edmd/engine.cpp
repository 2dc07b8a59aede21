#include "sim/edmd/engine.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>
#include <vector>

#include "sim/core/constants.hpp"
#include "sim/core/error.hpp"
#include "sim/core/interrupt.hpp"
#include "sim/core/lattice.hpp"
#include "sim/core/packing.hpp"
#include "sim/core/walls.hpp"
#include "sim/edmd/cell_rows.hpp"
#include "sim/edmd/collision_rules.hpp"
#include "sim/edmd/event_queue.hpp"
#include "sim/edmd/prediction.hpp"
#include "sim/edmd/scan_kernel.hpp"
#include "sim/edmd/wall_collision.hpp"

namespace granular::edmd {
namespace {

using core::Int3;
using core::kGradient;
using core::kNever;
using core::Vec3;

/// Reduced-unit physics parameters of one engine instance.
struct Physics {
  double shear_rate = 0.0;  ///< reduced gamma_dot (1 or 0)
  double kappa = 0.4;
  double mu = 0.0;
  double beta0 = -1.0;
  double tc = 0.0;  ///< collapse guard (reduced time)
  /// Bounded mode: walls (bottom, top) at z = -+Lz/2, z not periodic, no Lees-Edwards
  /// (shear_rate above is then 0; the walls' speeds drive the flow).
  std::vector<core::Wall> walls;
  Vec3 gravity = Vec3::Zero();  ///< uniform acceleration of the free particles (bounded only)
};

/// The wall particles of one wall, binned on the engine's x-y cell grid in the wall's own frame
/// (the sites do not move in it): a free particle in the wall's layer of cells tracks the
/// column of this grid it faces (like the Lees-Edwards strip) and tests the 3 x 3 cells around.
struct WallGrid {
  int side = -1;
  double vx = 0.0;         ///< wall speed along x
  double x0 = 0.0;         ///< x displacement at t = 0 (Box::wall_shift_x)
  double contact_z = 0.0;  ///< centre height of a grain touching the backstop
  double sigma_c = 1.0;    ///< contact distance grain - wall particle, (1 + sigma_w)/2
  std::int32_t first = 0;  ///< obstacle index of the wall's first site
  std::vector<std::int32_t> start;  ///< per cell (x fastest): first site; one past the end last
  std::vector<Vec3> sites;          ///< wall-frame positions at t = 0, grouped by cell
};

/// Bits of a partner's collision counter that a prediction keeps (PendingEvent): it is valid
/// while they match the partner's counter. A false match needs 2^24 collisions of the partner
/// within one pending event of the particle, which no run comes near.
constexpr std::uint32_t kCountMask = (std::uint32_t{1} << 24) - 1;

/// The cell of a particle in 6 bytes (per-axis indices below 2^15; setup_grid() checks),
/// read as an Int3.
struct CellIndex {
  std::int16_t c[3] = {0, 0, 0};
  CellIndex() = default;
  CellIndex(const Int3& v)  // NOLINT(google-explicit-constructor): a cell is an Int3
      : c{static_cast<std::int16_t>(v[0]), static_cast<std::int16_t>(v[1]),
          static_cast<std::int16_t>(v[2])} {}
  operator Int3() const { return Int3(c[0], c[1], c[2]); }  // NOLINT(google-explicit-constructor)
  [[nodiscard]] std::int32_t operator[](int d) const { return c[d]; }
  void set(int d, std::int32_t v) { c[d] = static_cast<std::int16_t>(v); }
};
static_assert(sizeof(CellIndex) == 6);
/// Most cells per axis that CellIndex holds.
constexpr std::int32_t kMaxCellsPerAxis = 32767;

/// The pending event of one particle (24 bytes: the counter and the transit kind share a word).
struct PendingEvent {
  double t_coll = kNever;
  double t_transit = kNever;
  std::int32_t partner = -1;
  std::uint32_t partner_count : 24 = 0;  ///< the partner's counter at the prediction (kCountMask)
  std::int32_t transit_kind : 8 = -1;  ///< 2*d + (up ? 1 : 0) for axis d, 6/7 for strip -/+
};
static_assert(sizeof(PendingEvent) == 24);

/// Partners below -1 are obstacles of the walls (which never change, so such a prediction is
/// only invalidated by its owner's own collisions): partner = -2 - o, with o the index of a wall
/// particle (walls in order) or, past all of them, of a wall's backstop plane.
constexpr std::int32_t obstacle_partner(std::int32_t o) { return -2 - o; }
constexpr std::int32_t obstacle_of(std::int32_t partner) { return -2 - partner; }

/// Events per particle between two relabellings of the particles in cell order. A relabelling
/// is a full restore (N predictions), about 1 % of the work at this period; it keeps the
/// per-particle arrays local, which matters once they outgrow the caches (+15 % at N = 1e6).
constexpr double kRelabelEvents = 50.0;

/// std::nearbyint(x) in the default rounding mode (ties to even), exactly, for |x| < 2^51:
/// adding and subtracting 1.5 * 2^52 rounds to an integer. Inline, where nearbyint is a library
/// call on baseline x86-64 (its instruction, roundsd, needs SSE4.1).
inline double round_to_int(double x) {
  constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52 (IEEE arithmetic: not folded)
  return (x + kMagic) - kMagic;
}

constexpr std::int8_t kStripDown = 6;
constexpr std::int8_t kStripUp = 7;

template <class Rest, bool kRough>
class EdmdEngine final : public core::Engine {
 public:
  EdmdEngine(const Physics& phys, Rest rest, const core::ParticleState& s)
      : EdmdEngine(phys, rest, core::ParticleState(s)) {}
  /// The same from a state that the engine keeps as its synchronised state (no copy of it);
  /// take_state() gives it back.
  EdmdEngine(const Physics& phys, Rest rest, core::ParticleState&& s)
      : phys_(phys),
        rest_(rest),
        bounded_(!phys.walls.empty()),
        gravity_(!phys.walls.empty() && phys.gravity.squaredNorm() > 0.0),
        g_(gravity_ ? phys.gravity : Vec3::Zero()) {
    sync_ = std::move(s);
    restore(sync_, {});
  }
  /// The synchronised state at time(), moved out of the engine (which is then unusable).
  [[nodiscard]] core::ParticleState take_state() {
    (void)state();
    return std::move(sync_);
  }

  [[nodiscard]] std::string name() const override { return "edmd"; }
  [[nodiscard]] double time() const override { return time_; }
  [[nodiscard]] core::EngineCounters counters() const override { return counters_; }
  void add_observer(core::Observer* o) override { observers_.push_back(o); }
  void reset_counters() override {
    counters_ = {};
    next_relabel_ = relabel_period();
  }

  /// Processes the events up to t_end. Returns early, between two events, when a stop is
  /// requested (core::interrupt_requested(), polled every 1024 events): time() is then the last
  /// event's time, and restart_extra() continues exactly, as if the call had not stopped.
  void advance_to(double t_end) override {
    while (queue_.top_key() <= t_end) {
      if ((counters_.events & 0x3FF) == 0 && core::interrupt_requested()) {
        time_ = std::max(time_, now_);
        return;
      }
      if (counters_.events >= next_relabel_) {
        // Periodic relabelling in cell order (locality of the per-particle arrays), every
        // kRelabelEvents events per particle: deterministic, and a restart continues the same
        // schedule because the restart data carry next_relabel_ and the whole internal state.
        // The engine rebuilds from its own synchronised state (rebuild() only reads it), with
        // no copy of it (a copy was the run's memory peak at large N).
        time_ = now_;
        rebuild(state(), relabel_extra());
        continue;
      }
      const std::size_t i = queue_.top();
      const PendingEvent& ev = events_[i];
      ++counters_.events;
      guard_progress(ev);
      if (ev.t_coll <= ev.t_transit) {
        set_now(ev.t_coll);
        if (!valid(ev.partner, ev.partner_count)) {
          ++counters_.invalid_events;
          predict(i);
          continue;
        }
        if (ev.partner < -1) {
          wall_collide(i, obstacle_of(ev.partner));
        } else {
          collide(i, static_cast<std::size_t>(ev.partner));
        }
      } else {
        set_now(ev.t_transit);
        transit(i, ev.transit_kind);
      }
    }
    time_ = std::max(time_, t_end);
    set_now(time_);
  }

  const core::ParticleState& state() override {
    sync_.time = time_;
    sync_.box.le_offset = offset(time_);
    for (std::size_t k = 0; k < n_; ++k) {
      const auto i = static_cast<std::size_t>(id_[k]);
      const HotSlot& h = rows_.at(k);
      sync_.x[i] = h.x + h.v * (time_ - h.t);
      sync_.v[i] = h.v;
      if (gravity_) {
        // The stored states are in the frame falling freely since t0_ (see lab_position()).
        const double tau = time_ - t0_;
        sync_.x[i] += (0.5 * tau * tau) * g_;
        sync_.v[i] += tau * g_;
      }
      if constexpr (kRough) sync_.omega[i] = spin_[k];
      // The images and Lees-Edwards shifts are kept in sync_ itself (transit()).
    }
    return sync_;
  }

  /// Restart data: the counters and last collision times that a relabelling keeps, plus the
  /// engine's complete internal state (stored delayed states, pending events, collision
  /// counters, labels and the within-cell order of the cell store), so that restore() continues
  /// exactly where the run stood, at any sample, without re-predicting anything.
  void write_restart(core::RestartSink& sink) const override {
    // One array at a time (a checkpoint writes each into the file as it comes).
    {
      const core::RestartExtra rel = relabel_extra();
      for (const auto& [name, v] : rel.real) sink.real(name, v);
      for (const auto& [name, v] : rel.integer) sink.integer(name, v);
    }
    // Each array goes to the sink row by row (one row per label), so a checkpoint file takes
    // it in blocks and no whole array is built here.
    auto put_real = [&](const char* name, std::size_t per, auto&& fill) {
      sink.real_rows(name, n_, per, fill);
    };
    auto put_integer = [&](const char* name, std::size_t per, auto&& fill) {
      sink.integer_rows(name, n_, per, fill);
    };
    // The stored states in three arrays (older checkpoints hold them as edmd.hot, 7 values per
    // label; restore_exact() reads both).
    put_real("edmd.hot_x", 3, [&](std::size_t k, std::vector<double>& out) {
      for (int d = 0; d < 3; ++d) out.push_back(rows_.at(k).x[d]);
    });
    put_real("edmd.hot_v", 3, [&](std::size_t k, std::vector<double>& out) {
      for (int d = 0; d < 3; ++d) out.push_back(rows_.at(k).v[d]);
    });
    put_real("edmd.hot_t", 1,
             [&](std::size_t k, std::vector<double>& out) { out.push_back(rows_.at(k).t); });
    put_real("edmd.event_times", 2, [&](std::size_t k, std::vector<double>& out) {
      out.push_back(events_[k].t_coll);
      out.push_back(events_[k].t_transit);
    });
    put_real("edmd.le_shift", 1,
             [&](std::size_t k, std::vector<double>& out) { out.push_back(le_shift(k)); });
    put_real("edmd.t_last_collision", 1,
             [&](std::size_t k, std::vector<double>& out) { out.push_back(t_last_coll_[k]); });
    if constexpr (kRough)
      put_real("edmd.spin", 3, [&](std::size_t k, std::vector<double>& out) {
        for (int d = 0; d < 3; ++d) out.push_back(spin_[k][d]);
      });
    put_integer("edmd.events", 3, [&](std::size_t k, std::vector<std::int64_t>& out) {
      out.push_back(events_[k].partner);
      out.push_back(events_[k].partner_count);
      out.push_back(events_[k].transit_kind);
    });
    // The label table in four arrays (older checkpoints hold it whole, 11 values per label, as
    // edmd.labels; restore_exact() reads both).
    put_integer("edmd.label_ids", 2, [&](std::size_t k, std::vector<std::int64_t>& out) {
      out.push_back(id_[k]);
      out.push_back(rows_.slot_of(k));
    });
    put_integer("edmd.label_cells", 3, [&](std::size_t k, std::vector<std::int64_t>& out) {
      for (int d = 0; d < 3; ++d) out.push_back(cell_[k][d]);
    });
    put_integer("edmd.label_images", 3, [&](std::size_t k, std::vector<std::int64_t>& out) {
      for (int d = 0; d < 3; ++d) out.push_back(image(k)[d]);
    });
    put_integer("edmd.label_counts", 3, [&](std::size_t k, std::vector<std::int64_t>& out) {
      out.push_back(strip_[k]);
      out.push_back(ncoll_[k]);
      out.push_back(rapid_[k]);
    });
    const std::vector<double> scalars = {time_, now_, last_event_time_, t0_};
    sink.real("edmd.scalars", scalars);
    const std::vector<std::int64_t> iscalars = {stalled_, next_relabel_,
                                                static_cast<std::int64_t>(rows_.capacity())};
    sink.integer("edmd.scalars", iscalars);
    sink.integer("edmd.rows", rows_.layout());
  }

  /// Restores a run: exactly from restart_extra()'s internal state when the extra data holds it
  /// (checkpoints of this engine), else by rebuilding from the synchronised state (a new run, or
  /// a state from elsewhere).
  void restore(const core::ParticleState& s, const core::RestartExtra& extra) override {
    if (extra.real.count("edmd.hot_x") != 0 || extra.real.count("edmd.hot") != 0) {
      restore_exact(s, extra);
    } else {
      rebuild(s, extra);
    }
  }

  /// (Re)builds the engine from a synchronised state. Particles get internal labels in cell
  /// order (id_ maps a label back to the particle id, which is all observers and outputs see),
  /// so neighbours are close in every per-particle array, and the hot data is laid out in cell
  /// order (CellRows). Used at the start, at every relabelling, and for states from elsewhere;
  /// `extra` may carry the counters and last collision times (relabel_extra()).
  void rebuild(const core::ParticleState& s, const core::RestartExtra& extra) {
    adopt(s);
    time_ = s.time;
    t0_ = s.time;  // the falling frame (gravity) coincides with the lab frame at the start
    set_now(s.time);  // after setup_grid(): offset() needs 1 / Lx
    // Temporaries are scoped so that they are gone before the cell store is built (the
    // build is the engine's memory peak).
    std::vector<Int3> cell_of_id(n_);
    for (std::size_t i = 0; i < n_; ++i)
      for (int d = 0; d < 3; ++d) cell_of_id[i][d] = floor_cell(s.x[i][d], d);
    {
      std::vector<std::size_t> key(n_);
      for (std::size_t i = 0; i < n_; ++i) {
        const Int3& c = cell_of_id[i];
        key[i] = (static_cast<std::size_t>(c[2]) * static_cast<std::size_t>(nc_[1]) +
                  static_cast<std::size_t>(c[1])) * static_cast<std::size_t>(nc_[0]) +
                 static_cast<std::size_t>(c[0]);
      }
      id_.resize(n_);
      std::iota(id_.begin(), id_.end(), 0);
      std::stable_sort(id_.begin(), id_.end(),
                       [&](std::int32_t a, std::int32_t b) { return key[a] < key[b]; });
    }
    const std::vector<double>* t_last = nullptr;
    if (auto it = extra.real.find("t_last_collision");
        it != extra.real.end() && it->second.size() == n_)
      t_last = &it->second;
    cell_.resize(n_);
    if constexpr (kRough) spin_.resize(n_);
    t_last_coll_.assign(n_, -kNever);
    for (std::size_t k = 0; k < n_; ++k) {
      const auto i = static_cast<std::size_t>(id_[k]);
      cell_[k] = cell_of_id[i];
      if constexpr (kRough) spin_[k] = sync_.omega[i];
      if (t_last) t_last_coll_[k] = (*t_last)[i];
    }
    std::vector<Int3>().swap(cell_of_id);
    rows_.build_from(nc_, cell_, [&](std::size_t k) {
      const auto i = static_cast<std::size_t>(id_[k]);
      HotSlot h;
      h.x = s.x[i];
      h.v = s.v[i];
      h.t = s.time;
      return h;
    });
    check_slot_range();
    ncoll_.assign(n_, 0);
    rapid_.assign(n_, 0);
    if (auto it = extra.integer.find("counters");
        it != extra.integer.end() && (it->second.size() == 6 || it->second.size() == 7))
      set_counters(it->second);
    const std::int64_t period = relabel_period();
    next_relabel_ = (counters_.events / period + 1) * period;
    strip_.assign(n_, -1);
    for (std::size_t i = 0; i < n_; ++i) strip_[i] = compute_strip(i);
    events_.assign(n_, PendingEvent{});
    queue_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) predict(i);
  }

  [[nodiscard]] std::size_t memory_bytes() const override {
    return rows_.memory_bytes() + events_.capacity() * sizeof(PendingEvent) +
           queue_.memory_bytes() + cell_.capacity() * sizeof(CellIndex) +
           strip_.capacity() * sizeof(std::int32_t) + ncoll_.capacity() * sizeof(std::uint32_t) +
           t_last_coll_.capacity() * sizeof(double) + rapid_.capacity() * sizeof(std::int32_t) +
           id_.capacity() * sizeof(std::int32_t) +
           spin_.capacity() * sizeof(Vec3);
  }

 private:
  /// Image counts and accumulated Lees-Edwards x shift of label k: kept in sync_ (by particle
  /// id), not in a per-label copy, since only a wrap across a box face changes them.
  [[nodiscard]] Int3& image(std::size_t k) { return sync_.image[static_cast<std::size_t>(id_[k])]; }
  [[nodiscard]] const Int3& image(std::size_t k) const {
    return sync_.image[static_cast<std::size_t>(id_[k])];
  }
  [[nodiscard]] double& le_shift(std::size_t k) {
    return sync_.le_shift_x[static_cast<std::size_t>(id_[k])];
  }
  [[nodiscard]] double le_shift(std::size_t k) const {
    return sync_.le_shift_x[static_cast<std::size_t>(id_[k])];
  }

  /// Takes the size, box and output arrays of state `s` and sets up the cell grid. `s` may be
  /// sync_ itself (a relabelling, or a state moved into the engine).
  void adopt(const core::ParticleState& s) {
    n_ = s.size();
    box_ = s.box;
    if (&s != &sync_) sync_ = s;
    if (kRough && sync_.omega.size() != n_) sync_.omega.assign(n_, Vec3::Zero());
    if (sync_.image.size() != n_) sync_.image.assign(n_, Int3::Zero());
    if (sync_.le_shift_x.size() != n_) sync_.le_shift_x.assign(n_, 0.0);
    if (sync_.species.size() != n_) sync_.species.assign(n_, 0);
    setup_grid();
  }

  /// Counters from their restart array (6 entries before the wall collisions were counted).
  void set_counters(const std::vector<std::int64_t>& c) {
    counters_.events = c[0];
    counters_.collisions = c[1];
    counters_.cell_crossings = c[2];
    counters_.invalid_events = c[3];
    counters_.regularised = c[4];
    counters_.rapid = c[5];
    counters_.wall_collisions = c.size() > 6 ? c[6] : 0;
  }

  /// What a relabelling carries over: the counters and the last collision times (by id).
  [[nodiscard]] core::RestartExtra relabel_extra() const {
    core::RestartExtra e;
    e.integer["counters"] = {counters_.events,         counters_.collisions,
                             counters_.cell_crossings, counters_.invalid_events,
                             counters_.regularised,    counters_.rapid,
                             counters_.wall_collisions};
    std::vector<double> t_last(n_);
    for (std::size_t k = 0; k < n_; ++k) t_last[static_cast<std::size_t>(id_[k])] = t_last_coll_[k];
    e.real["t_last_collision"] = std::move(t_last);
    return e;
  }

  /// Restores restart_extra()'s internal state. The synchronised state `s` must be the one the
  /// engine reported at that moment: it is recomputed from the internal state and compared bit
  /// for bit, so an extra that does not belong to its state is refused.
  void restore_exact(const core::ParticleState& s, const core::RestartExtra& extra) {
    const std::size_t n = s.size();
    auto fail = [](const std::string& what) {
      throw core::SimulationError("edmd: restart data " + what);
    };
    // The named array `k` of `arrays` (real or integer), which must hold `size` values.
    auto array = [&](const auto& arrays, const char* k, std::size_t size) -> const auto& {
      const auto f = arrays.find(k);
      if (f == arrays.end()) fail(std::string("lack ") + k);
      if (f->second.size() != size)
        fail(std::string(k) + " has " + std::to_string(f->second.size()) + " values, expected " +
             std::to_string(size));
      return f->second;
    };
    auto real = [&](const char* k, std::size_t size) -> const std::vector<double>& {
      return array(extra.real, k, size);
    };
    auto integer = [&](const char* k, std::size_t size) -> const std::vector<std::int64_t>& {
      return array(extra.integer, k, size);
    };
    // The stored states, 7 values per label: whole (older checkpoints) or from three parts.
    std::vector<double> hot_joined;
    const std::vector<double>* hot_table = nullptr;
    if (extra.real.count("edmd.hot") != 0) {
      hot_table = &real("edmd.hot", 7 * n);
    } else {
      const auto& hx = real("edmd.hot_x", 3 * n);
      const auto& hv = real("edmd.hot_v", 3 * n);
      const auto& ht = real("edmd.hot_t", n);
      hot_joined.resize(7 * n);
      for (std::size_t k = 0; k < n; ++k) {
        for (std::size_t d = 0; d < 3; ++d) {
          hot_joined[7 * k + d] = hx[3 * k + d];
          hot_joined[7 * k + 3 + d] = hv[3 * k + d];
        }
        hot_joined[7 * k + 6] = ht[k];
      }
      hot_table = &hot_joined;
    }
    const auto& hot = *hot_table;
    const auto& ev_t = real("edmd.event_times", 2 * n);
    const auto& le = real("edmd.le_shift", n);
    const auto& tl = real("edmd.t_last_collision", n);
    const auto& ev_i = integer("edmd.events", 3 * n);
    // The label table, 11 values per label: whole (older checkpoints) or from its four parts.
    std::vector<std::int64_t> joined;
    const std::vector<std::int64_t>* per_table = nullptr;
    if (extra.integer.count("edmd.labels") != 0) {
      per_table = &integer("edmd.labels", 11 * n);
    } else {
      const auto& ids = integer("edmd.label_ids", 2 * n);
      const auto& cells = integer("edmd.label_cells", 3 * n);
      const auto& images = integer("edmd.label_images", 3 * n);
      const auto& counts = integer("edmd.label_counts", 3 * n);
      joined.resize(11 * n);
      for (std::size_t k = 0; k < n; ++k) {
        std::int64_t* q = &joined[11 * k];
        for (std::size_t c = 0; c < 2; ++c) q[c] = ids[2 * k + c];
        for (std::size_t c = 0; c < 3; ++c) {
          q[2 + c] = cells[3 * k + c];
          q[5 + c] = images[3 * k + c];
          q[8 + c] = counts[3 * k + c];
        }
      }
      per_table = &joined;
    }
    const auto& per = *per_table;
    // Checkpoints written before the bounded scenes hold 3 scalars and 6 counters.
    const auto scal_it = extra.real.find("edmd.scalars");
    const auto& scal =
        real("edmd.scalars", scal_it != extra.real.end() && scal_it->second.size() == 3 ? 3 : 4);
    const auto& iscal = integer("edmd.scalars", 3);
    const auto cnt_it = extra.integer.find("counters");
    const auto& cnt =
        integer("counters", cnt_it != extra.integer.end() && cnt_it->second.size() == 6 ? 6 : 7);
    const std::vector<double>* spin = kRough ? &real("edmd.spin", 3 * n) : nullptr;

    adopt(s);
    time_ = scal[0];
    if (time_ != s.time) fail("belong to t = " + std::to_string(time_) + ", not to the state's t");
    set_now(scal[1]);
    last_event_time_ = scal[2];
    t0_ = scal.size() > 3 ? scal[3] : 0.0;
    stalled_ = iscal[0];
    next_relabel_ = iscal[1];
    // iscal[2], the largest row capacity, is informative only: the stored layout (edmd.rows)
    // gives the rows' slots.
    set_counters(cnt);

    id_.resize(n_);
    cell_.resize(n_);
    strip_.resize(n_);
    ncoll_.resize(n_);
    rapid_.resize(n_);
    t_last_coll_.assign(tl.begin(), tl.end());
    events_.assign(n_, PendingEvent{});
    if constexpr (kRough) spin_.resize(n_);
    std::vector<std::int64_t> slot(n_);
    std::vector<char> seen(n_, 0);
    std::vector<HotSlot> data(n_);
    for (std::size_t k = 0; k < n_; ++k) {
      const std::int64_t* p = &per[11 * k];
      if (p[0] < 0 || static_cast<std::size_t>(p[0]) >= n_ || seen[static_cast<std::size_t>(p[0])])
        fail("have an invalid label table at label " + std::to_string(k));
      seen[static_cast<std::size_t>(p[0])] = 1;
      id_[k] = static_cast<std::int32_t>(p[0]);
      slot[k] = p[1];
      for (int d = 0; d < 3; ++d) {
        if (p[2 + d] < 0 || p[2 + d] >= nc_[d])
          fail("put label " + std::to_string(k) + " in a cell outside the grid");
        cell_[k].set(d, static_cast<std::int32_t>(p[2 + d]));
        if (p[5 + d] != sync_.image[static_cast<std::size_t>(p[0])][d])
          fail("do not reproduce the image of particle " + std::to_string(p[0]) +
               " (the state and the engine data of the checkpoint disagree)");
      }
      strip_[k] = static_cast<std::int32_t>(p[8]);
      ncoll_[k] = static_cast<std::uint32_t>(p[9]);
      rapid_[k] = static_cast<std::int32_t>(p[10]);
      PendingEvent& ev = events_[k];
      ev.t_coll = ev_t[2 * k];
      ev.t_transit = ev_t[2 * k + 1];
      const std::int64_t partner = ev_i[3 * k], kind = ev_i[3 * k + 2];
      if (partner < obstacle_partner(n_obstacles_ - 1) || partner >= static_cast<std::int64_t>(n_) ||
          kind < -1 || kind > kStripUp)
        fail("have an invalid pending event at label " + std::to_string(k));
      ev.partner = static_cast<std::int32_t>(partner);
      ev.partner_count = static_cast<std::uint32_t>(ev_i[3 * k + 1]) & kCountMask;
      ev.transit_kind = static_cast<std::int8_t>(kind);
      for (int d = 0; d < 3; ++d) {
        data[k].x[d] = hot[7 * k + static_cast<std::size_t>(d)];
        data[k].v[d] = hot[7 * k + 3 + static_cast<std::size_t>(d)];
      }
      data[k].t = hot[7 * k + 6];
      if constexpr (kRough)
        for (int d = 0; d < 3; ++d) spin_[k][d] = (*spin)[3 * k + static_cast<std::size_t>(d)];
    }
    for (std::size_t k = 0; k < n_; ++k)
      if (le[k] != le_shift(k))
        fail("do not reproduce the Lees-Edwards shift of particle " + std::to_string(id_[k]) +
             " (the state and the engine data of the checkpoint disagree)");
    std::vector<std::int32_t> sequence(n_);
    std::iota(sequence.begin(), sequence.end(), 0);
    std::stable_sort(sequence.begin(), sequence.end(),
                     [&](std::int32_t a, std::int32_t b) { return slot[a] < slot[b]; });
    // The rows' slot ranges (checkpoints from before the per-row capacities lack them and get
    // a fresh layout, which continues the same trajectory: capacities never change the order
    // inside a row).
    const auto rows_it = extra.integer.find("edmd.rows");
    try {
      rows_.build(nc_, cell_, std::move(data), &sequence,
                  rows_it != extra.integer.end() ? &rows_it->second : nullptr);
    } catch (const std::invalid_argument& e) {
      fail(std::string("have an unusable cell layout (") + e.what() + ")");
    }
    check_slot_range();
    queue_.resize(n_);
    for (std::size_t k = 0; k < n_; ++k)
      queue_.update(k, std::min(events_[k].t_coll, events_[k].t_transit));
    // The state the run reported must follow from the internal state, bit for bit (its images
    // and Lees-Edwards shifts were checked against the labels above: state() keeps them).
    const core::ParticleState given = sync_;
    const core::ParticleState& mine = state();
    for (std::size_t i = 0; i < n_; ++i)
      if (mine.x[i] != given.x[i] || mine.v[i] != given.v[i] ||
          (kRough && mine.omega[i] != given.omega[i]))
        fail("do not reproduce the state of particle " + std::to_string(i) +
             " (the state and the engine data of the checkpoint disagree)");
  }

  [[nodiscard]] std::int64_t relabel_period() const {
    return static_cast<std::int64_t>(kRelabelEvents * static_cast<double>(n_)) + 1;
  }

  // ---- geometry -------------------------------------------------------------------------
  /// Lees-Edwards offset at time t, in [0, Lx). floor() instead of fmod(): the product
  /// gamma_dot Lz t already carries a rounding error of the same size as the floor form's.
  [[nodiscard]] double offset(double t) const {
    if (phys_.shear_rate == 0.0) return 0.0;
    const double lx = box_.length[0];
    const double s = box_.le_offset_t0 + phys_.shear_rate * box_.length[kGradient] * t;
    double d = s - lx * std::floor(s * inv_len_[0]);
    if (d >= lx) d -= lx;
    if (d < 0.0) d += lx;
    return d;
  }

  /// Minimum image of dr = x_j - x_i, dv = v_j - v_i with Lees-Edwards shifts at offset d.
  void min_image(Vec3& dr, Vec3& dv, double d) const {
    const Vec3& L = box_.length;
    if (dr[2] > 0.5 * L[2]) {
      dr[2] -= L[2];
      dr[0] -= d;
      dv[0] -= phys_.shear_rate * L[2];
    } else if (dr[2] < -0.5 * L[2]) {
      dr[2] += L[2];
      dr[0] += d;
      dv[0] += phys_.shear_rate * L[2];
    }
    dr[0] -= L[0] * round_to_int(dr[0] * inv_len_[0]);
    dr[1] -= L[1] * round_to_int(dr[1] * inv_len_[1]);
  }

  /// Position of particle i at time t in the frame of its stored state: the lab frame, or under
  /// gravity the frame falling freely since t0_ (in it every grain flies in a straight line, so
  /// grain pairs and the scan kernel need no gravity terms; walls and cells are in the lab).
  [[nodiscard]] Vec3 position(std::size_t i, double t) const {
    const HotSlot& h = rows_.at(i);
    return h.x + h.v * (t - h.t);
  }
  /// Lab-frame position and velocity of particle i at time t.
  [[nodiscard]] Vec3 lab_position(std::size_t i, double t) const {
    Vec3 x = position(i, t);
    if (gravity_) x += (0.5 * (t - t0_) * (t - t0_)) * g_;
    return x;
  }
  [[nodiscard]] Vec3 lab_velocity(std::size_t i, double t) const {
    Vec3 v = rows_.at(i).v;
    if (gravity_) v += (t - t0_) * g_;
    return v;
  }
  /// x offset of wall w at time t, in [0, Lx) (the floor form of offset()).
  [[nodiscard]] double wall_offset(std::size_t w, double t) const {
    const double lx = box_.length[0];
    const double s = walls_[w].vx * t + walls_[w].x0;
    double d = s - lx * std::floor(s * inv_len_[0]);
    if (d >= lx) d -= lx;
    if (d < 0.0) d += lx;
    return d;
  }
  /// The wall whose layer of cells particle i is in (0 bottom, 1 top), or -1.
  [[nodiscard]] int wall_layer(std::size_t i) const {
    if (!bounded_) return -1;
    if (cell_[i][2] == 0) return 0;
    if (cell_[i][2] == nc_[2] - 1) return 1;
    return -1;
  }

  /// Brings particle i's stored state up to now_ and returns it.
  HotSlot& sync(std::size_t i) {
    HotSlot& h = rows_.at(i);
    h.x += h.v * (now_ - h.t);
    h.t = now_;
    return h;
  }

  void set_now(double t) {
    now_ = t;
    offset_now_ = offset(t);
    if (bounded_)
      for (std::size_t w = 0; w < 2; ++w) wall_off_now_[w] = wall_offset(w, t);
  }

  /// The scan packs slot indices into 26 bits (ScanList).
  void check_slot_range() const {
    if (rows_.slot_count() > ScanList::kMaxSlot)
      throw core::SimulationError("the event-driven cell store needs " +
                                  std::to_string(rows_.slot_count()) + " slots, more than the " +
                                  std::to_string(ScanList::kMaxSlot) +
                                  " the collision scan can address (N is too large for one core)");
  }

  // ---- cells ----------------------------------------------------------------------------
  void setup_grid() {
    const Vec3& L = box_.length;
    nc_ = grid_cells(L, n_);
    if (bounded_) {
      // A wall particle must be reachable from its wall's layer of cells only: the cells along z
      // are at least the contact distance plus the sites' jitter towards the interior wide.
      double reach = 1.0;
      for (const auto& w : phys_.walls) {
        double jz = 0.0;
        for (const auto& x : w.sites) jz = std::max(jz, std::abs(x[2] - w.plane_z));
        reach = std::max(reach, 0.5 * (1.0 + w.diameter) + jz);
      }
      nc_[2] = std::min(nc_[2], static_cast<std::int32_t>(std::floor(L[2] / reach * (1.0 - 1e-12))));
    }
    for (int d = 0; d < 3; ++d) {
      if (nc_[d] > kMaxCellsPerAxis)
        throw core::SimulationError("box edge " + std::to_string(d) + " needs " +
                                    std::to_string(nc_[d]) + " cells, more than the " +
                                    std::to_string(kMaxCellsPerAxis) + " the engine indexes");
      if (nc_[d] < 4) {
        std::ostringstream m;
        m << "box edge " << d << " is " << L[d]
          << " sigma; the cell list needs at least 4 sigma per axis (increase N or the aspect)";
        throw core::SimulationError(m.str());
      }
      cw_[d] = L[d] / nc_[d];
      inv_len_[d] = 1.0 / L[d];
    }
    if (bounded_) setup_walls();
  }

  /// Bins the wall particles of each wall on the x-y cell grid of the wall's frame.
  void setup_walls() {
    walls_.assign(2, WallGrid{});
    std::int32_t first = 0;
    const auto cells = static_cast<std::size_t>(nc_[0]) * static_cast<std::size_t>(nc_[1]);
    for (std::size_t w = 0; w < 2; ++w) {
      const core::Wall& src = phys_.walls[w];
      WallGrid& g = walls_[w];
      g.side = src.side;
      g.vx = src.velocity_x;
      g.x0 = box_.wall_shift_x[w];
      g.contact_z = src.backstop_contact_z();
      g.sigma_c = 0.5 * (1.0 + src.diameter);
      if (g.sigma_c > std::min(cw_[0], cw_[1]))
        throw core::SimulationError("wall particles larger than the cells of the grid");
      g.first = first;
      std::vector<std::size_t> cell_of(src.sites.size());
      g.start.assign(cells + 1, 0);
      for (std::size_t k = 0; k < src.sites.size(); ++k) {
        const Vec3& x = src.sites[k];
        cell_of[k] = static_cast<std::size_t>(floor_cell(x[1], 1)) * static_cast<std::size_t>(nc_[0]) +
                     static_cast<std::size_t>(floor_cell(x[0], 0));
        ++g.start[cell_of[k] + 1];
      }
      for (std::size_t c = 0; c < cells; ++c) g.start[c + 1] += g.start[c];
      g.sites.resize(src.sites.size());
      std::vector<std::int32_t> fill(g.start.begin(), g.start.end() - 1);
      for (std::size_t k = 0; k < src.sites.size(); ++k)
        g.sites[static_cast<std::size_t>(fill[cell_of[k]]++)] = src.sites[k];
      first += static_cast<std::int32_t>(src.sites.size());
    }
    n_sites_ = first;
    n_obstacles_ = first + 2;
  }

  [[nodiscard]] std::int32_t floor_cell(double x, int d) const {
    auto c = static_cast<std::int32_t>(std::floor((x + 0.5 * box_.length[d]) / cw_[d]));
    return std::clamp(c, 0, nc_[d] - 1);
  }

  /// Strip cell: the x cell of the opposite boundary layer's grid that particle i faces across
  /// the sliding face (-1 when i is not in a boundary layer or there is no shear).
  /// Between walls: the column of its wall's site grid that particle i faces (-1 when it is not
  /// in a wall's layer of cells).
  [[nodiscard]] std::int32_t compute_strip(std::size_t i) const {
    if (bounded_) {
      const int w = wall_layer(i);
      if (w < 0) return -1;
      const double lx = box_.length[0];
      double u = lab_position(i, now_)[0] - wall_off_now_[w];
      u -= lx * std::floor((u + 0.5 * lx) * inv_len_[0]);
      return floor_cell(u, 0);
    }
    if (phys_.shear_rate == 0.0) return -1;
    const std::int32_t cz = cell_[i][2];
    const double d = offset_now_;
    const double x = position(i, now_)[0];
    double u;
    if (cz == nc_[2] - 1) {
      u = x - d;  // top layer seen from the bottom grid
    } else if (cz == 0) {
      u = x + d;  // bottom layer seen from the top grid
    } else {
      return -1;
    }
    const double lx = box_.length[0];
    u -= lx * std::floor((u + 0.5 * lx) * inv_len_[0]);
    return floor_cell(u, 0);
  }

  // ---- prediction -----------------------------------------------------------------------
  /// The 3 x 3 x 3 neighbour cells of particle i as per-axis cell indices and image shifts.
  /// The image shift of a cell (periodic wrap, Lees-Edwards offset and velocity jump) is the
  /// same for all its particles, because a particle's stored position is wrapped exactly when
  /// its cell index wraps; across the sliding face the x image of the whole cell is chosen from
  /// its centre (the strip frame is only defined modulo Lx).
  struct NeighbourPlan {
    std::int32_t cx[2][3];  ///< [across][dx]: own grid, or the opposite layer's grid (strip)
    double sx[2][3];
    std::int32_t cy[3];
    double sy[3];
    std::int32_t cz[3];
    double sz[3];
    bool across[3];
    bool absent[3];  ///< no cells there (beyond a wall)
    double svx[3];  ///< LE velocity jump of the image layer
    bool run[2];    ///< [across]: the 3 x cells are consecutive, in one row, with one image shift
  };

  /// x shift of the image of the opposite boundary layer's column `column` nearest to x, seen
  /// across the sliding face on `side` (+1: above the top layer, -1: below the bottom one).
  [[nodiscard]] double across_shift_x(double side, std::int32_t column, double x) const {
    const double shift = side * offset_now_;
    const double centre = -0.5 * box_.length[0] + (column + 0.5) * cw_[0] + shift - x;
    return shift - box_.length[0] * round_to_int(centre * inv_len_[0]);
  }

  NeighbourPlan make_plan(std::size_t i, const Vec3& xi) const {
    NeighbourPlan p{};
    const Int3& c = cell_[i];
    const Vec3& L = box_.length;
    for (int k = 0; k < 3; ++k) {
      const int d = k - 1;
      std::int32_t x = c[0] + d;
      p.sx[0][k] = 0.0;
      if (x < 0) {
        x += nc_[0];
        p.sx[0][k] = -L[0];
      } else if (x >= nc_[0]) {
        x -= nc_[0];
        p.sx[0][k] = L[0];
      }
      p.cx[0][k] = x;
      std::int32_t y = c[1] + d;
      p.sy[k] = 0.0;
      if (y < 0) {
        y += nc_[1];
        p.sy[k] = -L[1];
      } else if (y >= nc_[1]) {
        y -= nc_[1];
        p.sy[k] = L[1];
      }
      p.cy[k] = y;
      std::int32_t z = c[2] + d;
      p.sz[k] = 0.0;
      p.across[k] = false;
      p.svx[k] = 0.0;
      double side = 0.0;
      if (z < 0) {
        z += nc_[2];
        side = -1.0;
      } else if (z >= nc_[2]) {
        z -= nc_[2];
        side = 1.0;
      }
      p.cz[k] = z;
      p.absent[k] = bounded_ && side != 0.0;
      if (side != 0.0 && !bounded_) {
        p.sz[k] = side * L[2];
        if (strip_[i] >= 0) {
          p.across[k] = true;
          p.svx[k] = side * phys_.shear_rate * L[2];
          for (int m = 0; m < 3; ++m) {
            const std::int32_t sxc = (strip_[i] + m - 1 + nc_[0]) % nc_[0];
            p.cx[1][m] = sxc;
            p.sx[1][m] = across_shift_x(side, sxc, xi[0]);
          }
        }
      }
    }
    for (int a = 0; a < 2; ++a)
      p.run[a] = p.cx[a][1] == p.cx[a][0] + 1 && p.cx[a][2] == p.cx[a][1] + 1 &&
                 p.sx[a][1] == p.sx[a][0] && p.sx[a][2] == p.sx[a][0] &&
                 rows_.same_row(p.cx[a][0], p.cx[a][2]);
    return p;
  }

  /// Tests the listed candidates against a particle with velocity v (the scan kernel).
  void test_list(ScanList& list, const Vec3& v, ScanBest& best) const {
    list.seal();
    kernel_(rows_.data(), list, v[1], v[2], now_, best);
  }

  /// Appends slots [from, to) seen through shift s; a list that is full first has what it holds
  /// tested (only in extreme crowding) and is emptied.
  void list_run(ScanList& list, std::size_t from, std::size_t to, std::int32_t s, const Vec3& v,
                ScanBest& best) const {
    if (!list.fits(to - from)) {
      test_list(list, v, best);
      list.clear();
    }
    list.add_run(from, to, s);
  }

  /// Scans the neighbour cells dz, dy, dx of particle i in the given index ranges (0..2 =
  /// offsets -1..1), skipping across-LE layers when `skip_across`; the fast path serves cells
  /// away from the x and z box faces (no x wrap, no sliding-face strip): most of them.
  void scan_cells(std::size_t i, const Vec3& xi, const Vec3& vi, int z0, int z1, int y0, int y1,
                  int x0, int x1, bool skip_across, ScanBest& best) const {
    const Int3& c = cell_[i];
    if (interior(c)) {
      ScanList list;
      collect_interior(c, xi, vi, z0, z1, y0, y1, x0, x1, list, best);
      test_list(list, vi, best);
      return;
    }
    scan(xi, vi, make_plan(i, xi), z0, z1, y0, y1, x0, x1, skip_across, best);
  }

  /// True for cells away from the x and z box faces, which scan_cells() lists on the fast path.
  [[nodiscard]] bool interior(const Int3& c) const {
    return c[0] >= 1 && c[0] <= nc_[0] - 2 && c[2] >= 1 && c[2] <= nc_[2] - 2 &&
           rows_.same_row(c[0] - 1, c[0] + 1);
  }

  /// predict(i); predict(j) for the two partners of a collision, interleaved when both are
  /// interior: both candidate lists are built (and their first cache lines prefetched) before
  /// either is scanned, so the second one's misses overlap the first scan. Same results, in the
  /// same order, as the two calls.
  void predict_pair(std::size_t i, std::size_t j) {
    if (!interior(cell_[i]) || !interior(cell_[j])) {
      predict(i);
      predict(j);
      return;
    }
    const Vec3 xi = position(i, now_), xj = position(j, now_);
    const Vec3 vi = rows_.at(i).v, vj = rows_.at(j).v;
    ScanBest bi, bj;
    ScanList li, lj;
    collect_interior(cell_[i], xi, vi, 0, 2, 0, 2, 0, 2, li, bi);
    collect_interior(cell_[j], xj, vj, 0, 2, 0, 2, 0, 2, lj, bj);
    test_list(li, vi, bi);
    test_list(lj, vj, bj);
    finish_prediction(i, xi, bi);
    finish_prediction(j, xj, bj);
  }

  /// collect() for an interior cell c: the x cells x0..x1 of each row are one run in one chunk,
  /// and only y can wrap, so the candidates need just one image shift per y offset. Lists the
  /// same candidates in the same order, with the same shifts, as make_plan() + collect().
  void collect_interior(const Int3& c, const Vec3& xi, const Vec3& vi, int z0, int z1, int y0,
                        int y1, int x0, int x1, ScanList& list, ScanBest& best) const {
    const HotSlot* slots = rows_.data();
    const std::int32_t cx = c[0] - 1 + x0;
    const std::int32_t l = rows_.local(cx);
    const std::int32_t cells = x1 - x0 + 1;
    // One image shift per y offset; a single shared one when no y offset wraps (the kernels
    // then broadcast it).
    std::int32_t y_of[3] = {0, 0, 0};
    std::int32_t shift_of[3] = {0, 0, 0};
    list.shift[list.n_shift++] = ScanShift{0.0 - xi[0], 0.0 - xi[1], 0.0 - xi[2], vi[0] - 0.0};
    for (int ky = y0; ky <= y1; ++ky) {
      std::int32_t y = c[1] + ky - 1;
      double sy = 0.0;
      if (y < 0) {
        y += nc_[1];
        sy = -box_.length[1];
      } else if (y >= nc_[1]) {
        y -= nc_[1];
        sy = box_.length[1];
      }
      y_of[ky] = y;
      if (sy != 0.0) {
        shift_of[ky] = list.n_shift;
        list.shift[list.n_shift++] = ScanShift{0.0 - xi[0], sy - xi[1], 0.0 - xi[2], vi[0] - 0.0};
      }
    }
    // Locate all runs first (independent loads, prefetches), then list them.
    static constexpr int kOrder[3] = {1, 0, 2};  // as in collect()
    std::size_t from[9], to[9];
    std::int32_t sh[9];
    int m = 0;
    for (const int kz : kOrder) {
      if (kz < z0 || kz > z1) continue;
      const std::int32_t z = c[2] + kz - 1;
      for (const int ky : kOrder) {
        if (ky < y0 || ky > y1) continue;
        const std::size_t r = rows_.row(cx, y_of[ky], z);
        const CellRows::Start* st = rows_.starts(r);
        const std::size_t base = rows_.base(r);
        from[m] = base + static_cast<std::size_t>(st[l]);
        to[m] = base + static_cast<std::size_t>(st[l + cells]);
        __builtin_prefetch(slots + from[m]);
        sh[m++] = shift_of[ky];
      }
    }
    for (int k = 0; k < m; ++k) list_run(list, from[k], to[k], sh[k], vi, best);
  }

  /// Tests particle i against every particle of the neighbour cells dz, dy, dx in the given
  /// index ranges (0..2 = offsets -1..1); skips across-LE layers when `skip_across`.
  /// Two passes: collect() lists the candidates of every run of slots (ScanList) and prefetches
  /// each run's first cache line, the scan kernel (scan_kernel.hpp) then tests them. The runs
  /// lie in up to 27 unrelated places in memory; locating them all first lets their cache misses
  /// overlap instead of queueing behind each test.
  void scan(const Vec3& xi, const Vec3& vi, const NeighbourPlan& p, int z0, int z1, int y0, int y1,
            int x0, int x1, bool skip_across, ScanBest& cand) const {
    ScanList list;
    collect(xi, vi, p, z0, z1, y0, y1, x0, x1, skip_across, list, cand);
    test_list(list, vi, cand);
  }

  void collect(const Vec3& xi, const Vec3& vi, const NeighbourPlan& p, int z0, int z1, int y0,
               int y1, int x0, int x1, bool skip_across, ScanList& list, ScanBest& cand) const {
    const HotSlot* slots = rows_.data();
    const bool whole = x0 == 0 && x1 == 2;
    auto add = [&](std::size_t r, std::int32_t l, std::int32_t cells, std::int32_t shift) {
      const CellRows::Start* st = rows_.starts(r);
      const std::size_t base = rows_.base(r);
      const std::size_t from = base + static_cast<std::size_t>(st[l]);
      const std::size_t to = base + static_cast<std::size_t>(st[l + cells]);
      __builtin_prefetch(slots + from);
      list_run(list, from, to, shift, vi, cand);
    };
    auto add_shift = [&](double bx, double by, double bz, double ux) {
      list.shift[list.n_shift] = ScanShift{bx, by, bz, ux};
      return list.n_shift++;
    };
    // Centre first (offset 0, then -1, +1): the earliest partner is most often in the particle's
    // own row, and an early small best time lets the pre-test reject more of the rest.
    static constexpr int kOrder[3] = {1, 0, 2};
    for (const int kz : kOrder) {
      if (kz < z0 || kz > z1 || p.absent[kz]) continue;
      const int a = p.across[kz] ? 1 : 0;
      if (a && skip_across) continue;
      const double bz = p.sz[kz] - xi[2];
      const double ux = vi[0] - p.svx[kz];
      const std::int32_t* cx = p.cx[a];
      const double* sx = p.sx[a];
      for (const int ky : kOrder) {
        if (ky < y0 || ky > y1) continue;
        const double by = p.sy[ky] - xi[1];
        if (whole && p.run[a]) {
          add(rows_.row(cx[0], p.cy[ky], p.cz[kz]), rows_.local(cx[0]), 3,
              add_shift(sx[0] - xi[0], by, bz, ux));
          continue;
        }
        for (int kx = x0; kx <= x1; ++kx)
          add(rows_.row(cx[kx], p.cy[ky], p.cz[kz]), rows_.local(cx[kx]), 1,
              add_shift(sx[kx] - xi[0], by, bz, ux));
      }
    }
  }

  /// Full re-prediction of particle i at time now_: earliest collision against all particles in
  /// the 27 neighbour cells (strip cells across the sliding face) and the next transit. After a
  /// transit along axis d (direction dir) it also scans the across-LE cells that transit made
  /// i a neighbour of (scan_new_across()).
  void predict(std::size_t i, int d = -1, int dir = 0) {
    const Vec3 xi = position(i, now_);
    const Vec3 vi = rows_.at(i).v;
    ScanBest best;
    scan_cells(i, xi, vi, 0, 2, 0, 2, 0, 2, false, best);
    if (d >= 0) scan_new_across(i, xi, vi, d, dir, best);
    if (bounded_) scan_walls(i, best);
    finish_prediction(i, xi, best);
  }

  /// The across-LE neighbour relation is not symmetric: a particle j of one boundary layer lists
  /// i of the other one when i's cell is within one column of j's strip, and i lists j when j's
  /// cell is within one column of i's strip, two grids offset by the LE offset. So a move of i
  /// can make i a neighbour of particles j that are not among i's own across cells: an x
  /// transit in direction dir makes i a neighbour of the j in the strip columns dir and 2 dir
  /// from i's strip (the j whose strip is one column beyond i's new cell), and a y or z transit
  /// (entering a boundary layer, or wrapping across the sliding face) makes i a neighbour of the
  /// j up to two columns from its strip. Unless i or j is fully re-predicted before they meet,
  /// no other event scans such a pair: the collision was missed and the spheres passed into
  /// each other (issue 12 item 6: overlaps of up to 0.5 sigma, found at once by the next full
  /// prediction as a "rapid" collision at zero gap). This scans those cells, for particles in a
  /// boundary layer of a sheared box; a strip transit needs nothing more than predict_face().
  void scan_new_across(std::size_t i, const Vec3& xi, const Vec3& vi, int d, int dir,
                       ScanBest& best) const {
    if (bounded_ || phys_.shear_rate == 0.0 || strip_[i] < 0 || d > 2) return;
    // Strip columns strip + m, m in [m_lo, m_hi] by step, and y offsets y0..y1 (0..2 = -1..1).
    int m_lo = -2, m_hi = 2, step = 4;  // y or z transit: columns strip - 2 and strip + 2
    int y0 = 0, y1 = 2;
    if (d == 0) {  // x transit: columns strip + dir and strip + 2 dir
      m_lo = std::min(dir, 2 * dir);
      m_hi = std::max(dir, 2 * dir);
      step = 1;
    } else if (d == 1) {
      y0 = y1 = dir + 1;  // the new row
    }
    // The across layer and its image shift, as in make_plan().
    const Vec3& L = box_.length;
    const bool top = cell_[i][2] == nc_[2] - 1;
    const double side = top ? 1.0 : -1.0;
    const std::int32_t cz = top ? 0 : nc_[2] - 1;
    const double bz = side * L[2] - xi[2];
    const double ux = vi[0] - side * phys_.shear_rate * L[2];
    std::int32_t cx[2];
    double bx[2];
    int n_col = 0;
    for (int m = m_lo; m <= m_hi; m += step) {
      const std::int32_t c = (strip_[i] + m + 2 * nc_[0]) % nc_[0];
      cx[n_col] = c;
      bx[n_col++] = across_shift_x(side, c, xi[0]) - xi[0];
    }
    ScanList list;
    for (int ky = y0; ky <= y1; ++ky) {
      std::int32_t y = cell_[i][1] + ky - 1;
      double sy = 0.0;
      if (y < 0) {
        y += nc_[1];
        sy = -L[1];
      } else if (y >= nc_[1]) {
        y -= nc_[1];
        sy = L[1];
      }
      for (int k = 0; k < n_col; ++k) {
        const std::size_t r = rows_.row(cx[k], y, cz);
        const CellRows::Start* st = rows_.starts(r);
        const std::int32_t l = rows_.local(cx[k]);
        if (st[l] == st[l + 1]) continue;  // empty cell
        list.shift[list.n_shift] = ScanShift{bx[k], sy - xi[1], bz, ux};
        const std::size_t base = rows_.base(r);
        list_run(list, base + static_cast<std::size_t>(st[l]),
                 base + static_cast<std::size_t>(st[l + 1]), list.n_shift++, vi, best);
      }
    }
    if (list.n > 0) test_list(list, vi, best);
  }

  /// Between walls: the earliest contact of particle i (in a wall's layer of cells) with the
  /// wall particles of the 3 x 3 cells of its wall's grid around it, or with the backstop.
  /// Against a wall particle the relative acceleration is g (quartic, Eqs. 8-10), else the
  /// relative motion is straight (quadratic).
  void scan_walls(std::size_t i, ScanBest& best) const {
    const int w = wall_layer(i);
    if (w < 0) return;
    const WallGrid& g = walls_[static_cast<std::size_t>(w)];
    const Vec3 x = lab_position(i, now_);
    const Vec3 v = lab_velocity(i, now_);
    const double side = g.side;
    const double tb =
        plane_contact_time(side * (g.contact_z - x[2]), -side * v[2], -0.5 * side * g_[2]);
    if (now_ + tb < best.t) {
      best.t = now_ + tb;
      best.partner = obstacle_partner(n_sites_ + w);
    }
    const Vec3 dv(v[0] - g.vx, v[1], v[2]);
    const double off = wall_off_now_[w];
    const Vec3& L = box_.length;
    // Every event of a grain in a wall layer rescans its wall cells, so only contacts before
    // its next event matter: a site farther than the grain can travel relative to it by then,
    // |dv| tau + |g| tau^2 / 2 beyond contact, is skipped (exactly, before the costly quartic).
    PendingEvent transit;
    next_transit_bounded(i, transit);
    const double tau = std::min(best.t, transit.t_transit) - now_;
    const double reach = g.sigma_c + dv.norm() * tau + 0.5 * g_.norm() * tau * tau;
    const double reach2 = std::isfinite(reach) ? reach * reach : kNever;
    for (int dy = -1; dy <= 1; ++dy) {
      const std::int32_t cy = (cell_[i][1] + dy + nc_[1]) % nc_[1];
      for (int dx = -1; dx <= 1; ++dx) {
        const std::int32_t cx = (strip_[i] + dx + nc_[0]) % nc_[0];
        const auto c = static_cast<std::size_t>(cy) * static_cast<std::size_t>(nc_[0]) +
                       static_cast<std::size_t>(cx);
        for (std::int32_t k = g.start[c]; k < g.start[c + 1]; ++k) {
          const Vec3& site = g.sites[static_cast<std::size_t>(k)];
          Vec3 dr(x[0] - (site[0] + off), x[1] - site[1], x[2] - site[2]);
          dr[0] -= L[0] * round_to_int(dr[0] * inv_len_[0]);
          dr[1] -= L[1] * round_to_int(dr[1] * inv_len_[1]);
          if (dr.squaredNorm() > reach2) continue;
          const double t = gravity_ ? quartic_contact_time(dr, dv, g_, g.sigma_c)
                                    : quadratic_contact_time(dr, dv, g.sigma_c);
          if (now_ + t < best.t) {
            best.t = now_ + t;
            best.partner = obstacle_partner(g.first + k);
          }
        }
      }
    }
  }

  /// Re-prediction after a transit that only made new cells adjacent (velocity unchanged): the
  /// pending collision, if still valid, remains the earliest against the old neighbours (pairs
  /// predicted later by those neighbours are held in their own entries), so only the new face
  /// of 9 cells (x, y, z transit) or the new strip column (strip transit) is scanned.
  void predict_face(std::size_t i, int d, int dir) {
    const PendingEvent& old = events_[i];
    if (!valid(old.partner, old.partner_count)) {
      predict(i, d, dir);
      return;
    }
    const Vec3 xi = position(i, now_);
    const Vec3 vi = rows_.at(i).v;
    ScanBest best;
    if (old.partner >= 0) {
      best.t = old.t_coll;
      best.partner = old.partner;
    }
    const int f = dir + 1;
    if (d == 3) {  // strip transit: the across layer's column strip + dir
      if (!bounded_) {  // between walls the strip is the wall column: only scan_walls() below
        const int kz = cell_[i][2] == nc_[2] - 1 ? 2 : 0;
        scan_cells(i, xi, vi, kz, kz, 0, 2, f, f, false, best);
      }
    } else if (d == 0) {
      // Across-LE cells are indexed by the strip, which an x transit does not change.
      scan_cells(i, xi, vi, 0, 2, 0, 2, f, f, true, best);
    } else if (d == 1) {
      scan_cells(i, xi, vi, 0, 2, f, f, 0, 2, false, best);
    } else {
      // z transit (not across the sliding face, see transit()): the far layer is new; entering
      // or leaving a boundary layer only adds or drops the strip cells, computed afresh.
      scan_cells(i, xi, vi, f, f, 0, 2, 0, 2, false, best);
    }
    scan_new_across(i, xi, vi, d, dir, best);
    // All nine wall cells (a superset of the new ones; few sites, and only in a wall layer).
    if (bounded_) scan_walls(i, best);
    finish_prediction(i, xi, best);
  }

  /// True when partner j (or none, j < 0) has not collided since it was predicted.
  [[nodiscard]] bool valid(std::int32_t j, std::uint32_t count) const {
    return j < 0 || (ncoll_[static_cast<std::size_t>(j)] & kCountMask) == count;
  }

  void finish_prediction(std::size_t i, const Vec3& xi, const ScanBest& best) {
    PendingEvent& ev = events_[i];
    ev = PendingEvent{};
    if (best.partner >= 0) {
      ev.t_coll = best.t;
      ev.partner = best.partner;
      ev.partner_count = ncoll_[static_cast<std::size_t>(best.partner)] & kCountMask;
    } else if (best.partner < -1) {  // a wall particle or a backstop
      ev.t_coll = best.t;
      ev.partner = best.partner;
    }
    next_transit(i, xi, ev);
    queue_.update(i, std::min(ev.t_coll, ev.t_transit));
  }

  void next_transit(std::size_t i, const Vec3& xi, PendingEvent& ev) const {
    if (bounded_) {
      next_transit_bounded(i, ev);
      return;
    }
    const Vec3& v = rows_.at(i).v;
    double best = kNever;
    std::int8_t kind = -1;
    for (int d = 0; d < 3; ++d) {
      const double lo = -0.5 * box_.length[d] + cell_[i][d] * cw_[d];
      double t = kNever;
      std::int8_t k = -1;
      if (v[d] > 0.0) {
        t = (lo + cw_[d] - xi[d]) / v[d];
        k = static_cast<std::int8_t>(2 * d + 1);
      } else if (v[d] < 0.0) {
        t = (lo - xi[d]) / v[d];
        k = static_cast<std::int8_t>(2 * d);
      }
      if (t < best) {
        best = t;
        kind = k;
      }
    }
    if (strip_[i] >= 0) {
      const bool top = cell_[i][2] == nc_[2] - 1;
      const double lx = box_.length[0];
      const double vu = v[0] + (top ? -1.0 : 1.0) * phys_.shear_rate * box_.length[2];
      double u = xi[0] + (top ? -1.0 : 1.0) * offset_now_;
      const double centre = -0.5 * lx + (strip_[i] + 0.5) * cw_[0];
      double rel = u - centre;
      rel -= lx * round_to_int(rel * inv_len_[0]);
      double t = kNever;
      std::int8_t k = -1;
      if (vu > 0.0) {
        t = (0.5 * cw_[0] - rel) / vu;
        k = kStripUp;
      } else if (vu < 0.0) {
        t = (-0.5 * cw_[0] - rel) / vu;
        k = kStripDown;
      }
      if (t < best) {
        best = t;
        kind = k;
      }
    }
    ev.t_transit = now_ + std::max(best, 0.0);
    ev.transit_kind = kind;
  }

  /// next_transit() between walls: no faces beyond the walls, the wall column as the strip, and
  /// under gravity parabolic flights in the lab frame (each face crossing is a root of a
  /// quadratic, plane_contact_time()).
  void next_transit_bounded(std::size_t i, PendingEvent& ev) const {
    const Vec3 x = lab_position(i, now_);
    const Vec3 v = lab_velocity(i, now_);
    double best = kNever;
    std::int8_t kind = -1;
    auto consider = [&](double t, int k) {
      if (t < best) {
        best = t;
        kind = static_cast<std::int8_t>(k);
      }
    };
    for (int d = 0; d < 3; ++d) {
      const double lo = -0.5 * box_.length[d] + cell_[i][d] * cw_[d];
      const double a = 0.5 * g_[d];
      if (d != 2 || cell_[i][2] != 0) consider(plane_contact_time(x[d] - lo, v[d], a), 2 * d);
      if (d != 2 || cell_[i][2] != nc_[2] - 1)
        consider(plane_contact_time(lo + cw_[d] - x[d], -v[d], -a), 2 * d + 1);
    }
    if (strip_[i] >= 0) {
      const auto& g = walls_[static_cast<std::size_t>(wall_layer(i))];
      const double lx = box_.length[0];
      double rel = x[0] - wall_off_now_[wall_layer(i)] - (-0.5 * lx + (strip_[i] + 0.5) * cw_[0]);
      rel -= lx * round_to_int(rel * inv_len_[0]);
      const double vu = v[0] - g.vx, a = 0.5 * g_[0];
      consider(plane_contact_time(rel + 0.5 * cw_[0], vu, a), kStripDown);
      consider(plane_contact_time(0.5 * cw_[0] - rel, -vu, -a), kStripUp);
    }
    ev.t_transit = now_ + best;
    ev.transit_kind = kind;
  }

  // ---- events ---------------------------------------------------------------------------
  void collide(std::size_t i, std::size_t j) {
    HotSlot& hi = sync(i);
    HotSlot& hj = sync(j);
    Vec3 dr = hj.x - hi.x;
    Vec3 dv = hj.v - hi.v;
    min_image(dr, dv, offset_now_);
    const double r = dr.norm();
    const Vec3 k = dr / r;
    const Vec3 g = -dv;  // v_i - v_j (image frame)
    const bool regularised = regularise(i, static_cast<std::int64_t>(j));
    const double e = regularised ? 1.0 : rest_(k.dot(g));
    PairImpulse imp;
    double e_before = 0.0;
    if constexpr (kRough) {
      e_before = rotational_energy(i) + rotational_energy(j);
      // A regularised collision conserves energy: elastic and frictionless (with friction the
      // rattling grains of a loaded bed would still drain their energy and collapse).
      imp = rough_collision(k, g, spin_[i], spin_[j], e, regularised ? 0.0 : phys_.mu,
                            regularised ? -1.0 : phys_.beta0, phys_.kappa, 1.0);
      spin_[i] += imp.dw;
      spin_[j] += imp.dw;
    } else {
      imp = smooth_collision(k, g, e);
    }
    const Vec3 vi_old = hi.v;
    const Vec3 vj_old = hj.v;
    hi.v += imp.dv_i;
    hj.v += imp.dv_j;
    ++ncoll_[i];
    ++ncoll_[j];
    ++counters_.collisions;
    track_collapse(i);
    track_collapse(j);
    if (!observers_.empty()) {
      core::CollisionRecord rec;
      rec.t = now_;
      rec.i = static_cast<std::size_t>(id_[i]);
      rec.j = static_cast<std::size_t>(id_[j]);
      rec.r_ij = dr;
      rec.impulse = imp.dv_j;  // m = 1
      double de = 0.5 * (vi_old.squaredNorm() + vj_old.squaredNorm() - hi.v.squaredNorm() -
                         hj.v.squaredNorm());
      if constexpr (kRough) de += e_before - rotational_energy(i) - rotational_energy(j);
      rec.energy_loss = de;
      rec.normal_speed = imp.vn;
      rec.regularised = regularised;
      for (auto* o : observers_) o->on_collision(rec);
    }
    t_last_coll_[i] = now_;
    t_last_coll_[j] = now_;
    predict_pair(i, j);
  }

  /// TC model: true, and counted, when the collision of i with j (j < 0: a wall) falls within
  /// tc of either grain's previous collision; it is then elastic and frictionless.
  bool regularise(std::size_t i, std::int64_t j) {
    if (!(phys_.tc > 0.0)) return false;
    const bool within = now_ - t_last_coll_[i] < phys_.tc ||
                        (j >= 0 && now_ - t_last_coll_[static_cast<std::size_t>(j)] < phys_.tc);
    if (within) ++counters_.regularised;
    return within;
  }

  /// Collision of particle i with obstacle o (a wall particle or a backstop): the wall rule
  /// (wall_collision.hpp, the infinite-mass limit of the pair rule) with the wall's velocity.
  void wall_collide(std::size_t i, std::int32_t o) {
    HotSlot& h = sync(i);
    const Vec3 x = lab_position(i, now_);
    const Vec3 v = lab_velocity(i, now_);
    const bool plane = o >= n_sites_;
    const std::size_t w = plane ? static_cast<std::size_t>(o - n_sites_)
                                : (o >= walls_[1].first ? 1 : 0);
    const WallGrid& g = walls_[w];
    Vec3 k(0.0, 0.0, static_cast<double>(g.side));
    Vec3 r = 0.5 * k;  // to the contact point on the backstop
    if (!plane) {
      const Vec3& site = g.sites[static_cast<std::size_t>(o - g.first)];
      const Vec3& L = box_.length;
      r = Vec3(site[0] + wall_off_now_[w] - x[0], site[1] - x[1], site[2] - x[2]);
      r[0] -= L[0] * round_to_int(r[0] * inv_len_[0]);
      r[1] -= L[1] * round_to_int(r[1] * inv_len_[1]);
      k = r / r.norm();
    }
    const Vec3 vw(g.vx, 0.0, 0.0);
    const double vn = k.dot(v - vw);
    const bool regularised = regularise(i, -1);
    const double e = regularised ? 1.0 : rest_(vn);
    WallCollisionResult res;
    double rot_before = 0.0;
    if constexpr (kRough) {
      rot_before = rotational_energy(i);
      res = wall_collision(k, v, spin_[i], vw, e, regularised ? 0.0 : phys_.mu,
                           regularised ? -1.0 : phys_.beta0, phys_.kappa, 1.0);
      spin_[i] += res.domega;
    } else {
      res = wall_collision(k, v, Vec3::Zero(), vw, e, 0.0, -1.0, phys_.kappa, 1.0);
    }
    h.v += res.dv;
    ++ncoll_[i];
    ++counters_.wall_collisions;
    track_collapse(i);
    if (!observers_.empty()) {
      core::CollisionRecord rec;
      rec.t = now_;
      rec.i = static_cast<std::size_t>(id_[i]);
      rec.j = -1;
      rec.wall = static_cast<int>(w);
      rec.r_ij = r;
      rec.impulse = -res.dv;  // momentum to the wall (m = 1)
      rec.wall_velocity = vw;
      const Vec3 after = v + res.dv - vw;
      double de = 0.5 * ((v - vw).squaredNorm() - after.squaredNorm());  // in the wall's frame
      if constexpr (kRough) de += rot_before - rotational_energy(i);
      rec.energy_loss = de;
      rec.normal_speed = vn;
      rec.regularised = regularised;
      for (auto* ob : observers_) ob->on_collision(rec);
    }
    t_last_coll_[i] = now_;
    predict(i);
  }

  [[nodiscard]] double rotational_energy(std::size_t i) const {
    // I = kappa m sigma^2 / 4 with m = sigma = 1
    return 0.125 * phys_.kappa * spin_[i].squaredNorm();
  }

  void track_collapse(std::size_t i) {
    if (now_ - t_last_coll_[i] < kCollapseGap * std::max(1.0, std::abs(now_))) {
      ++counters_.rapid;
      if (++rapid_[i] > kCollapseCollisions) {
        std::ostringstream m;
        m << "inelastic collapse detected: particle " << id_[i] << " had more than "
          << kCollapseCollisions << " consecutive collisions less than " << kCollapseGap
          << " time units apart at t = " << now_
          << "; regularise with collision.tc (TC model), raise the restitution (collision.e or "
             "collision.e0), or use the DEM engine";
        throw core::SimulationError(m.str());
      }
    } else {
      rapid_[i] = 0;
    }
  }

  void guard_progress(const PendingEvent& ev) {
    const double t = std::min(ev.t_coll, ev.t_transit);
    if (t <= last_event_time_) {
      if (++stalled_ > 50'000'000) {
        throw core::SimulationError("event loop stalled: 5e7 consecutive events at t = " +
                                    std::to_string(t) + " without time advancing");
      }
    } else {
      stalled_ = 0;
      last_event_time_ = t;
    }
  }

  void transit(std::size_t i, std::int8_t kind) {
    sync(i);
    ++counters_.cell_crossings;
    if (kind == kStripUp || kind == kStripDown) {
      const int dir = kind == kStripUp ? 1 : -1;
      strip_[i] = (strip_[i] + dir + nc_[0]) % nc_[0];
      predict_face(i, 3, dir);
      return;
    }
    const int d = kind / 2;
    const int dir = (kind % 2) ? 1 : -1;
    Int3 c = cell_[i];
    c[d] += dir;
    if (d == 0 && c[0] >= 0 && c[0] < nc_[0] && rows_.same_row(c[0], cell_[i][0])) {
      rows_.step_x(cell_[i], i, dir);  // same row, neighbour cell: one swap
      cell_[i] = c;
      predict_face(i, d, dir);
      return;
    }
    HotSlot h = rows_.remove(cell_[i], i);
    bool sheared_wrap = false;
    if (c[d] < 0 || c[d] >= nc_[d]) {
      if (bounded_ && d == kGradient)
        throw core::SimulationError("edmd: particle " + std::to_string(id_[i]) +
                                    " left the gap through a wall at t = " + std::to_string(now_));
      // Periodic wrap across the box face.
      c[d] = (c[d] + nc_[d]) % nc_[d];
      h.x[d] -= dir * box_.length[d];
      image(i)[d] += dir;
      if (d == kGradient && phys_.shear_rate != 0.0) {
        sheared_wrap = true;
        const double off = offset_now_;
        h.x[0] -= dir * off;
        h.v[0] -= dir * phys_.shear_rate * box_.length[2];
        le_shift(i) += dir * off;
        const double lx = box_.length[0];
        const double wraps = std::floor((h.x[0] + 0.5 * lx) * inv_len_[0]);
        h.x[0] -= wraps * lx;
        image(i)[0] += static_cast<std::int32_t>(wraps);
        c[0] = floor_cell(h.x[0], 0);
      }
    }
    cell_[i] = c;
    rows_.insert(c, h);
    check_slot_range();  // insert() may have grown the store
    if (d == kGradient) strip_[i] = compute_strip(i);
    if (sheared_wrap) {
      // The face-only argument needs the new own-layer cells to be exactly the old strip cells;
      // both come from floor() of positions rounded differently, so do not rely on it here.
      predict(i, d, dir);
    } else {
      predict_face(i, d, dir);
    }
  }

  Physics phys_;
  Rest rest_;
  ScanKernel kernel_ = default_scan_kernel();
  std::size_t n_ = 0;
  core::Box box_;
  Vec3 inv_len_ = Vec3::Ones();
  double time_ = 0.0;
  double now_ = 0.0;
  double offset_now_ = 0.0;  ///< LE offset at now_ (set_now)
  bool bounded_ = false;     ///< walls (Physics::walls)
  bool gravity_ = false;     ///< gravity on (bounded only)
  Vec3 g_ = Vec3::Zero();
  double t0_ = 0.0;          ///< origin of the falling frame of the stored states (gravity)
  std::vector<WallGrid> walls_;
  double wall_off_now_[2] = {0.0, 0.0};  ///< wall x offsets at now_ (set_now)
  std::int32_t n_sites_ = 0;      ///< wall particles of both walls
  std::int32_t n_obstacles_ = 0;  ///< wall particles and the two backstops
  double last_event_time_ = -kNever;
  std::int64_t stalled_ = 0;
  Int3 nc_ = Int3::Zero();
  Vec3 cw_ = Vec3::Ones();
  // Everything below is indexed by particle id, except the hot data in rows_ (by slot).
  CellRows rows_;
  std::vector<CellIndex> cell_;
  std::vector<std::int32_t> strip_;
  std::vector<std::uint32_t> ncoll_;  ///< collision counters (invalidate partners' predictions)
  std::vector<Vec3> spin_;
  std::vector<double> t_last_coll_;
  std::vector<std::int32_t> rapid_;
  std::vector<std::int32_t> id_;  ///< particle id of each internal label (cell order)
  std::int64_t next_relabel_ = 0;  ///< event count of the next relabelling
  std::vector<PendingEvent> events_;
  TournamentQueue queue_;
  core::EngineCounters counters_;
  std::vector<core::Observer*> observers_;
  core::ParticleState sync_;
};

Physics physics_of(const core::Scene& scene) {
  const core::UnitSystem u = core::reduced_units(scene);
  Physics p;
  p.shear_rate = scene.bounded() ? 0.0 : scene.shear_rate() * u.time;
  p.walls = core::make_walls(scene);
  p.gravity = scene.gravity() * (u.time * u.time / u.length);
  p.kappa = scene.particles.kappa;
  if (const auto* r = std::get_if<core::RoughWalton>(&scene.tangential)) {
    p.mu = r->mu;
    p.beta0 = r->beta0;
  }
  p.tc = scene.collapse.tc / u.time;
  return p;
}

/// The only std::visit over the scene's physics variants: maps them to the explicit list of
/// supported instantiations {ConstantE, ImpactVelocityE} x {smooth, rough}.
/// The engine of the scene's physics around `state`: copied from an lvalue, moved in (no copy
/// beside the engine's own) from an rvalue.
template <class State>
std::unique_ptr<core::Engine> build(const core::Scene& scene, State&& state) {
  const Physics phys = physics_of(scene);
  const core::UnitSystem u = core::reduced_units(scene);
  const bool rough = std::holds_alternative<core::RoughWalton>(scene.tangential);
  // One branch runs, so `state` is forwarded once.
  return std::visit(
      [&](const auto& r) -> std::unique_ptr<core::Engine> {
        using R = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<R, core::ConstantRestitution>) {
          const ConstantE rest{r.e};
          if (rough)
            return std::make_unique<EdmdEngine<ConstantE, true>>(phys, rest,
                                                                  std::forward<State>(state));
          return std::make_unique<EdmdEngine<ConstantE, false>>(phys, rest,
                                                                 std::forward<State>(state));
        } else {
          const ImpactVelocityE rest{r.e0, r.v0 * u.time / u.length};
          if (rough)
            return std::make_unique<EdmdEngine<ImpactVelocityE, true>>(phys, rest,
                                                                        std::forward<State>(state));
          return std::make_unique<EdmdEngine<ImpactVelocityE, false>>(phys, rest,
                                                                       std::forward<State>(state));
        }
      },
      scene.restitution);
}

void maxwell_velocities(std::vector<Vec3>& v, double theta, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, std::sqrt(theta));
  Vec3 mean = Vec3::Zero();
  for (auto& vi : v) {
    vi = Vec3(g(rng), g(rng), g(rng));
    mean += vi;
  }
  mean /= static_cast<double>(v.size());
  double k = 0.0;
  for (auto& vi : v) {
    vi -= mean;
    k += vi.squaredNorm();
  }
  const double scale = std::sqrt(3.0 * theta * static_cast<double>(v.size()) / k);
  for (auto& vi : v) vi *= scale;
}

}  // namespace

core::Int3 grid_cells(const core::Vec3& L, std::size_t n) {
  // Most cells per particle before the cells are widened (dilute boxes only).
  constexpr double kMaxCellsPerParticle = 64.0;
  double width = 1.0;
  const double cells_max = std::max(kMaxCellsPerParticle * static_cast<double>(n), 512.0);
  if (L.prod() > cells_max) width = std::max(1.0, std::cbrt(L.prod() / cells_max));
  Int3 nc;
  for (int d = 0; d < 3; ++d) {
    nc[d] = static_cast<std::int32_t>(std::floor(L[d] / width * (1.0 - 1e-12)));
    if (width > 1.0)
      nc[d] = std::max(nc[d], std::min<std::int32_t>(4, static_cast<std::int32_t>(L[d])));
  }
  return nc;
}

core::ParticleState initial_state(const core::Scene& scene) {
  const core::UnitSystem u = core::reduced_units(scene);
  const Vec3 L = scene.box_lengths() / u.length;
  const auto n = static_cast<std::size_t>(scene.particles.count);
  std::mt19937_64 rng(scene.seed);
  core::ParticleState s;
  s.time = 0.0;
  s.box.length = L;
  s.box.shear_rate = scene.shear_rate() * u.time;
  s.v.assign(n, Vec3::Zero());
  s.image.assign(n, Int3::Zero());
  s.le_shift_x.assign(n, 0.0);
  // Between walls the grains are placed in the slab that keeps every centre clear of the wall
  // particles (contact distance plus their jitter towards the interior), periodic in x and y.
  Physics melt_physics;
  Vec3 fill = L;
  if (const auto* w = std::get_if<core::Walls>(&scene.boundary)) {
    s.box.bounded = true;
    s.box.flow_offset = 0.5 * (w->top_velocity + w->bottom_velocity) * u.time / u.length;
    melt_physics.walls = core::make_walls(scene);
    for (auto& wall : melt_physics.walls) wall.velocity_x = 0.0;  // the melt stage is at rest
    fill[2] = L[2] - 2.0 * (0.5 * (1.0 + w->diameter / u.length) + w->jitter_z / u.length);
  }
  if (scene.initial.placement == core::Placement::kFccMelt) {
    const std::array<double, 3> aspect =
        s.box.bounded ? std::array<double, 3>{fill[0], fill[1], fill[2]} : scene.particles.box_aspect;
    s.x = core::fcc_positions(n, core::fcc_layout(scene.particles.count, aspect), fill, rng);
    if (scene.initial.melt_collisions_per_particle > 0.0) {
      // Melt stage: elastic smooth spheres, no shear (walls at rest), Maxwellian at theta = 1.
      // The melt engine takes `s` over as its own synchronised state and gives it back at the
      // end (no second copy of the state: the stage is the run's memory peak at large N); only
      // its positions are kept.
      const double shear_rate = s.box.shear_rate;
      s.box.shear_rate = 0.0;
      maxwell_velocities(s.v, 1.0, rng);
      const core::Box box = s.box;
      const double time = s.time;
      const bool had_species = !s.species.empty();
      {
        EdmdEngine<ConstantE, false> e(melt_physics, ConstantE{1.0}, std::move(s));
        const auto target = static_cast<std::int64_t>(scene.initial.melt_collisions_per_particle *
                                                      static_cast<double>(n) / 2.0);
        double t = 0.0;
        while (e.counters().collisions < target) {
          e.advance_to(t += 0.05);
          core::throw_if_interrupted("the melt stage of the initial state");
        }
        s = e.take_state();
        // Only the positions come from the melt: its clock, box offsets, images and the
        // arrays the engine added are not the run's.
        s.time = time;
        s.box = box;
        std::fill(s.image.begin(), s.image.end(), Int3::Zero());
        std::fill(s.le_shift_x.begin(), s.le_shift_x.end(), 0.0);
        if (!had_species) s.species.clear();
        for (std::size_t i = 0; i < n; ++i)
          for (int d = 0; d < (s.box.bounded ? 2 : 3); ++d)
            s.x[i][d] -= L[d] * std::floor(s.x[i][d] / L[d] + 0.5);
      }
      s.box.shear_rate = shear_rate;
      std::fill(s.v.begin(), s.v.end(), Vec3::Zero());
    }
  } else if (scene.initial.placement == core::Placement::kRandomDense) {
    // Amorphous start: random points, overlaps with grains, wall particles and backstops
    // removed by a soft-sphere quench (no lattice decides the structure in advance).
    s.x = core::random_dense_positions(n, {L, &melt_physics.walls}, rng);
  } else {
    s.x = core::random_sequential_positions(n, fill, rng);
  }
  if (scene.initial.velocity == core::VelocityInit::kPaperShear) {
    // Paper Sec. III: v_x = gamma_dot z + small random part, v_y = v_z = 0, no spin.
    std::uniform_real_distribution<double> noise(-1.0, 1.0);
    // Between walls the profile runs linearly from one wall's speed to the other's.
    const double amp = scene.initial.noise * 0.5 * s.box.shear_rate * L[2];
    for (std::size_t i = 0; i < n; ++i)
      s.v[i] = Vec3(s.box.flow_offset + s.box.shear_rate * s.x[i][2] + amp * noise(rng), 0.0, 0.0);
  } else {
    maxwell_velocities(s.v, scene.initial.temperature * u.time * u.time / (u.length * u.length),
                       rng);
  }
  if (!std::holds_alternative<core::Smooth>(scene.tangential)) s.omega.assign(n, Vec3::Zero());
  s.species.assign(n, 0);
  if (scene.initial.colouring == core::Colouring::kHalves)
    for (std::size_t i = 0; i < n; ++i) s.species[i] = s.x[i][2] > 0.0 ? 0 : 1;
  return s;
}

std::unique_ptr<core::Engine> make_engine(const core::Scene& scene) {
  return build(scene, initial_state(scene));
}

std::unique_ptr<core::Engine> make_engine(const core::Scene& scene,
                                          const core::ParticleState& state) {
  return build(scene, state);
}

}  // namespace granular::edmd
