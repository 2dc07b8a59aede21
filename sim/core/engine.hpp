#pragma once
/// @file engine.hpp
/// The small engine surface seen by the run driver (compare/run_driver) and the CLI. Both the
/// event-driven (edmd::) and the soft-sphere (dem::) engines implement it; inside each engine the
/// hot path is templated on the scene's physics terms.
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "sim/core/observer.hpp"
#include "sim/core/scene.hpp"
#include "sim/core/state.hpp"

namespace granular::core {

/// Counters reported in summary.json. Engines fill what applies to them.
struct EngineCounters {
  std::int64_t events = 0;           ///< all processed events (EDMD) or steps (DEM)
  std::int64_t collisions = 0;       ///< binary collisions (EDMD) or new contacts (DEM)
  std::int64_t cell_crossings = 0;   ///< EDMD cell-transit events (incl. LE strip events)
  std::int64_t invalid_events = 0;   ///< EDMD stale queue entries discarded
  std::int64_t regularised = 0;      ///< collisions made elastic by the collapse guard
  std::int64_t rapid = 0;            ///< EDMD collisions closer than kCollapseGap to the
                                     ///< particle's previous one (signature of collapse)
  std::int64_t wall_collisions = 0;  ///< EDMD collisions of a grain with a wall particle or a
                                     ///< wall's backstop (not in `collisions`)
  std::int64_t steps = 0;            ///< DEM time steps
  std::int64_t force_evaluations = 0;///< DEM force-loop evaluations (RK stages count)
};

/// Engine-specific restart data, as named flat arrays (e.g. DEM contact history).
struct RestartExtra {
  std::map<std::string, std::vector<double>> real;
  std::map<std::string, std::vector<std::int64_t>> integer;
};

/// Receives an engine's restart arrays one at a time (Engine::write_restart): a checkpoint
/// writer puts each into the file as it comes, so the engine never holds a copy of all of them.
/// A span is valid only during the call. Names are unique within real and within integer.
class RestartSink {
 public:
  /// Appends the `per_row` values of row k of an array to `out` (real_rows, integer_rows).
  template <typename T>
  using RowFill = std::function<void(std::size_t k, std::vector<T>& out)>;

  virtual ~RestartSink() = default;
  virtual void real(const std::string& name, std::span<const double> values) = 0;
  virtual void integer(const std::string& name, std::span<const std::int64_t> values) = 0;
  /// An array of `rows` rows of `per_row` values, made row by row by `fill`. A sink that writes
  /// a file takes it in blocks of rows, so the whole array never sits in memory; this default
  /// collects it and hands it to real() / integer().
  virtual void real_rows(const std::string& name, std::size_t rows, std::size_t per_row,
                         const RowFill<double>& fill) {
    real(name, collect(rows, per_row, fill));
  }
  virtual void integer_rows(const std::string& name, std::size_t rows, std::size_t per_row,
                            const RowFill<std::int64_t>& fill) {
    integer(name, collect(rows, per_row, fill));
  }

 protected:
  template <typename T>
  static std::vector<T> collect(std::size_t rows, std::size_t per_row, const RowFill<T>& fill) {
    std::vector<T> out;
    out.reserve(rows * per_row);
    for (std::size_t k = 0; k < rows; ++k) fill(k, out);
    return out;
  }
};

/// A sink that keeps copies of the arrays (tests, and hand-overs between engines in memory).
class RestartCollector final : public RestartSink {
 public:
  void real(const std::string& name, std::span<const double> values) override {
    extra.real[name].assign(values.begin(), values.end());
  }
  void integer(const std::string& name, std::span<const std::int64_t> values) override {
    extra.integer[name].assign(values.begin(), values.end());
  }
  RestartExtra extra;
};

class Engine {
 public:
  virtual ~Engine() = default;
  [[nodiscard]] virtual std::string name() const = 0;  ///< "edmd" | "dem"
  /// Advances to time t (reduced units, t >= time()). Collisions go to observers as they happen.
  virtual void advance_to(double t) = 0;
  [[nodiscard]] virtual double time() const = 0;
  /// Synchronised state at time(); valid until the next advance_to.
  [[nodiscard]] virtual const ParticleState& state() = 0;
  [[nodiscard]] virtual EngineCounters counters() const = 0;
  virtual void add_observer(Observer* observer) = 0;
  /// Instantaneous contact virial sum_{contacts} r_ij (x) F_ij (DEM); EDMD returns zero (its
  /// collisional stress comes from CollisionRecord impulses).
  [[nodiscard]] virtual Mat3 contact_virial() const { return Mat3::Zero(); }
  /// Mean contacts per particle Z = 2 (overlapping pairs) / N at time(); NaN for an engine
  /// without lasting contacts (hard spheres).
  [[nodiscard]] virtual double contact_number() const {
    return std::numeric_limits<double>::quiet_NaN();
  }
  /// Restart support: extra state, and replacing the state (after construction).
  /// Hands the engine-specific restart data (named arrays) to `sink`, one array at a time;
  /// restore() takes them back as a RestartExtra. Engines without such data put nothing.
  virtual void write_restart(RestartSink& /*sink*/) const {}
  /// The same arrays, collected into copies.
  [[nodiscard]] RestartExtra restart_extra() const {
    RestartCollector c;
    write_restart(c);
    return std::move(c.extra);
  }
  virtual void restore(const ParticleState& state, const RestartExtra& extra) = 0;
  /// Bytes held by the engine's particle, event and neighbour data (benchmarks, reports).
  [[nodiscard]] virtual std::size_t memory_bytes() const { return 0; }
  /// Resets time-averaged counters at the start of production (counters() then counts from 0).
  virtual void reset_counters() = 0;
};

/// Reduced units of a scene: length sigma, mass m, and time 1/gamma_dot when sheared, else
/// sigma/sqrt(theta0) when an initial temperature is given, else 1 s.
UnitSystem reduced_units(const Scene& scene);

/// Fewest production samples of the default sample schedule.
inline constexpr double kDefaultProductionSamples = 200.0;

/// The observables' sample interval in reduced time units: output.sample_interval when given,
/// else 0.1 time units or production / kDefaultProductionSamples, whichever is shorter (the
/// blocking analysis of the errors wants many samples; more than the flow's correlation
/// time resolves would cost time and add nothing).
[[nodiscard]] double sample_interval(const Scene& scene);

}  // namespace granular::core
