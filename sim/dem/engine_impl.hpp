#pragma once
/// @file engine_impl.hpp
/// The DEM engine template (see engine.hpp for the algorithm). Included only by
/// make_engine.cpp, which instantiates it for each supported contact model.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "sim/core/error.hpp"
#include "sim/core/interrupt.hpp"
#include "sim/dem/contact/contact_model.hpp"
#include "sim/dem/contact/verlet_contact.hpp"
#include "sim/dem/dopri5.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/model_params.hpp"
#include "sim/dem/neighbour_list.hpp"
#include "sim/dem/thread_team.hpp"
#include "sim/dem/wall_list.hpp"

namespace granular::dem {

/// Run settings of the engine, all reduced.
struct EngineSettings {
  double inertia = 0.1;        ///< I = kappa/4
  double dt = 0.0;             ///< fixed step (Verlet, fixed DP5) or initial step (adaptive)
  bool adaptive = false;       ///< adaptive Dormand-Prince
  double rtol = 0.0, atol = 0.0;
  double skin = 0.3;
  double max_overlap = 0.05;
  int threads = 1;
  double v_char = 1.0;         ///< characteristic impact speed used for dt (message)
  double time_unit = 1.0;      ///< seconds per reduced time unit (messages)
  std::vector<core::Wall> walls;        ///< between walls: bottom and top (else empty)
  core::Vec3 gravity = core::Vec3::Zero();  ///< reduced acceleration g t_u^2 / sigma
  /// A top wall under load (core::WallDrive::kLoad), reduced: its mass, the load W along -z,
  /// the spring constant K; the motor moves at the top wall's velocity_x.
  bool top_loaded = false;
  double top_mass = 1.0, top_load = 0.0, spring_constant = 0.0;
};

/// Velocity Verlet's force loop: the pairwise loop over the shortlist (force_job: Eigen
/// vectors, one contact after another) or verlet_rows (the touching pairs first, then four
/// contacts at a time, portable or AVX2). Models with a tangential force (spin) run
/// verlet_rows with AVX2 where the CPU has it (1.5x the pairwise loop's speed with Mindlin
/// springs on 1 thread, 1.4x on 2; sim/dem/README.md), else the pairwise loop: without AVX2 the
/// four lanes cost more than they save, and so does verlet_rows' chunking for smooth spheres,
/// whose contacts are cheap. The environment variable GRANULAR_DEM_KERNEL = pairwise, portable
/// or avx2 chooses (for tests and benchmarks): all three run the same trajectory bit for bit
/// (tests/dem).
enum class ForceKernel { kPairwise, kPortable, kAvx2 };
[[nodiscard]] inline ForceKernel force_kernel_from_env(bool with_spin) {
  const bool avx2 = contact::verlet_lanes_avx2_available();
  const char* env = std::getenv("GRANULAR_DEM_KERNEL");
  if (env == nullptr || *env == '\0')
    return with_spin && avx2 ? ForceKernel::kAvx2 : ForceKernel::kPairwise;
  const std::string v(env);
  if (v == "pairwise") return ForceKernel::kPairwise;
  if (v == "portable") return ForceKernel::kPortable;
  if (v == "avx2") {
    if (!avx2)
      throw core::SceneError("GRANULAR_DEM_KERNEL", v, "pairwise or portable (this CPU has no AVX2)");
    return ForceKernel::kAvx2;
  }
  throw core::SceneError("GRANULAR_DEM_KERNEL", v, "pairwise, portable or avx2");
}

/// The listed pairs of one thread's rows that were closer than 1 + margin when it was built
/// (touching, or nearly), in list order, as offsets per row and indices into the list. While the
/// particles have moved less than the margin allows (the neighbour list's own criterion with
/// the margin as skin), no other listed pair can touch, so velocity Verlet visits only these:
/// in a sheared packing about a third of the listed pairs (with friction) or a few percent
/// (frictionless). The forces, the contact history and the trajectory are the same as with the
/// whole list, bit for bit.
struct Shortlist {
  std::vector<std::int64_t> offsets;  ///< per row of the thread, relative to its first row
  std::vector<std::int64_t> pairs;    ///< list indices p
  // Per entry, copies of what verlet_rows reads for each pair (one load each, not two through p).
  std::vector<std::int32_t> row;      ///< the pair's row i
  std::vector<std::int32_t> partner;  ///< its partner j (list_.partner[p])
  std::vector<std::uint8_t> image;    ///< its image code (list_.image[p])
};

/// The columns of a force loop: positions, velocities and spins of the state vector y
/// (y = [x | v | omega | ...], one column of n per component), and the force and torque
/// columns it sums into (f, t: three columns of n each).
struct ForceColumns {
  const double *px, *py, *pz, *pvx, *pvy, *pvz, *pwx, *pwy, *pwz;
  double *fx, *fy, *fz, *tx, *ty, *tz;
  ForceColumns(const double* y, double* f, double* t, std::size_t n)
      : px(y), py(y + n), pz(y + 2 * n), pvx(y + 3 * n), pvy(y + 4 * n), pvz(y + 5 * n),
        pwx(y + 6 * n), pwy(y + 7 * n), pwz(y + 8 * n), fx(f), fy(f + n), fz(f + 2 * n), tx(t),
        ty(t + n), tz(t + 2 * n) {}
};

/// Statistics of one force evaluation.
struct ForceStats {
  double max_overlap = 0.0;
  std::int64_t worst_pair = -1;
  std::int64_t new_contacts = 0;
  std::int64_t changed = 0;  // history changes (post-step pass)
  core::Mat3 virial = core::Mat3::Zero();
  // Between walls: the grains' contact force on each wall, the wall contacts that began, and
  // the deepest grain-wall overlap (wall-list entry).
  std::array<core::Vec3, 2> wall_force{core::Vec3::Zero(), core::Vec3::Zero()};
  std::array<std::int64_t, 2> wall_new{0, 0};
  double max_wall_overlap = 0.0;
  std::int64_t worst_wall = -1;
  [[nodiscard]] double deepest() const { return std::max(max_overlap, max_wall_overlap); }
  /// Adds another member's wall forces and new wall contacts.
  void add_walls(const ForceStats& s) {
    for (std::size_t w = 0; w < 2; ++w) {
      wall_force[w] += s.wall_force[w];
      wall_new[w] += s.wall_new[w];
    }
  }
};

template <class Model>
class Engine final : public DemEngine {
 public:
  using Normal = typename Model::NormalLaw;
  static constexpr bool kSpring = Model::kHasSpring;
  static constexpr bool kSpin = Model::kNeedsSpin;

  /// `site_model` and `plane_model` are the pair law against a wall particle and against a
  /// backstop (make_engine.cpp: the wall's infinite mass and contact geometry); unused
  /// without walls.
  Engine(const Model& model, const Model& site_model, const Model& plane_model,
         const ReducedLaws& laws, const EngineSettings& settings, const core::ParticleState& state)
      : model_(model), site_model_(site_model), plane_model_(plane_model), laws_(laws),
        set_(settings), team_(std::make_unique<ThreadTeam>(settings.threads)),
        kernel_(force_kernel_from_env(kSpin)) {
    load_state(state);
  }

  [[nodiscard]] std::string name() const override { return "dem"; }
  [[nodiscard]] double time() const override { return time_; }
  [[nodiscard]] core::EngineCounters counters() const override { return counters_; }
  void add_observer(core::Observer* o) override { observers_.push_back(o); }
  void reset_counters() override { counters_ = {}; }
  [[nodiscard]] double time_step() const override { return set_.dt; }
  [[nodiscard]] std::int64_t list_builds() const override { return builds_; }
  [[nodiscard]] double max_overlap() const override { return last_max_overlap_; }
  [[nodiscard]] std::size_t memory_bytes() const override {
    std::size_t b = sizeof(double) * (y_.capacity() + f_.capacity() + tq_.capacity() +
                                      x_ref_.capacity() + ydot_.capacity() + le_shift_.capacity() +
                                      damping_.capacity());
    b += sizeof(std::int64_t) * list_.offsets.capacity() +
         sizeof(std::int32_t) * list_.partner.capacity() + list_.image.capacity() +
         active_.capacity() + sizeof(core::Int3) * image_.capacity();
    for (const auto& v : buffers_) b += sizeof(double) * v.capacity();
    for (const auto& l : shortlists_)
      b += sizeof(std::int64_t) * (l.offsets.capacity() + l.pairs.capacity()) +
           sizeof(std::int32_t) * (l.row.capacity() + l.partner.capacity()) + l.image.capacity();
    b += sizeof(double) * x_short_ref_.capacity();
    b += sizeof(std::int64_t) * wlist_.offsets.capacity() +
         (sizeof(std::int32_t) + 2) * wlist_.code.capacity() + sizeof(double) * wdamp_.capacity();
    return b;
  }

  void advance_to(double t) override {
    if (t < time_) throw core::SimulationError("dem: advance_to(" + std::to_string(t) +
                                               ") is before the current time " +
                                               std::to_string(time_));
    if (laws_.integrator == IntegratorKind::kVerlet) {
      const double span = t - time_;
      const double steps = std::floor(span / set_.dt + 1e-6);
      const auto n = static_cast<std::int64_t>(steps);
      // Blocks of kVerletBlock steps, one team job each; a stop request ends the call between
      // two blocks (full steps); a later advance_to(t) then takes the remaining steps of the
      // same schedule (time() accumulates the same sums).
      for (std::int64_t k = 0; k < n; k += kVerletBlock) {
        if (k > 0 && core::interrupt_requested()) return;
        verlet_steps(std::min(kVerletBlock, n - k), set_.dt);
      }
      const double rest = t - time_;
      if (rest > 1e-6 * set_.dt) verlet_steps(1, rest);
      time_ = t;  // snap (removes the rounding of the accumulated steps)
    } else {
      std::int64_t k = 0;
      while (time_ < t) {
        if ((++k & 63) == 0 && core::interrupt_requested()) return;  // between steps: exact
        dopri_step(t);
      }
      time_ = t;
      dp_->reset(time_);  // ARKODE's clock snaps too (a restart starts from exactly t)
    }
  }

  [[nodiscard]] const core::ParticleState& state() override {
    const std::size_t n = n_;
    auto& s = state_;
    s.time = time_;
    s.box = box0_;  // between walls: the apparent shear rate, the flow offset, the wall shifts
    s.box.length = core::Vec3(box_.length[0], box_.length[1], box_.length[2]);
    const double off = offset_at(time_);
    if (!bounded_) {
      s.box.shear_rate = box_.shear_rate;
      double wrapped = std::fmod(off, box_.length[0]);
      if (wrapped < 0.0) wrapped += box_.length[0];
      s.box.le_offset = wrapped;
    }
    s.x.resize(n);
    s.v.resize(n);
    s.omega.resize(n);
    s.image.resize(n);
    s.le_shift_x.resize(n);
    s.species = species_;
    const double* y = y_.data();
    const double lx = box_.length[0], ly = box_.length[1], lz = box_.length[2];
    for (std::size_t i = 0; i < n; ++i) {
      core::Vec3 x(y[i], y[n + i], y[2 * n + i]);
      core::Vec3 v(y[3 * n + i], y[4 * n + i], y[5 * n + i]);
      core::Int3 im = image_[i];
      double shift = le_shift_[i];
      const double kz = bounded_ ? 0.0 : std::floor((x[2] + 0.5 * lz) / lz);
      if (kz != 0.0) {
        x[2] -= kz * lz;
        x[0] -= kz * off;
        v[0] -= kz * box_.shear_rate * lz;
        im[2] += static_cast<std::int32_t>(kz);
        shift += kz * off;
      }
      const double kx = std::floor((x[0] + 0.5 * lx) / lx);
      x[0] -= kx * lx;
      im[0] += static_cast<std::int32_t>(kx);
      const double ky = std::floor((x[1] + 0.5 * ly) / ly);
      x[1] -= ky * ly;
      im[1] += static_cast<std::int32_t>(ky);
      s.x[i] = x;
      s.v[i] = v;
      s.omega[i] = core::Vec3(y[6 * n + i], y[7 * n + i], y[8 * n + i]);
      s.image[i] = im;
      s.le_shift_x[i] = shift;
    }
    return s;
  }

  [[nodiscard]] core::Mat3 contact_virial() const override {
    auto* self = const_cast<Engine*>(this);  // scratch buffers only; the state is not changed
    std::vector<double> f(3 * n_), tq(3 * n_),
        dxi(kSpring ? 3 * (list_.pairs() + wlist_.entries()) : 0);
    const ForceStats st = self->template compute<contact::SpringMode::kRate, true>(
        y_.data(), time_, f.data(), tq.data(), dxi.data(), 0.0);
    return st.virial;
  }

  [[nodiscard]] double contact_number() const override {
    return n_ > 0 ? 2.0 * static_cast<double>(contacts().size()) / static_cast<double>(n_) : 0.0;
  }

  [[nodiscard]] std::vector<std::pair<std::int32_t, std::int32_t>> contacts() const override {
    std::vector<std::pair<std::int32_t, std::int32_t>> out;
    const ImageShifts s = ImageShifts::make(box_at(time_));
    const double* y = y_.data();
    const std::size_t n = n_;
    for (std::size_t i = 0; i < n; ++i)
      for (auto p = list_.offsets[i]; p < list_.offsets[i + 1]; ++p) {
        const auto j = static_cast<std::size_t>(list_.partner[p]);
        const int c = list_.image[p];
        const double dx = y[j] - y[i] + s.x[c], dy = y[n + j] - y[n + i] + s.y[c],
                     dz = y[2 * n + j] - y[2 * n + i] + s.z[c];
        if (dx * dx + dy * dy + dz * dz < 1.0)
          out.emplace_back(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j));
      }
    return out;
  }

  [[nodiscard]] std::int64_t wall_contact_count() const override {
    std::int64_t c = 0;
    for (std::size_t q = 0; q < wlist_.entries(); ++q) c += wactive_[q];
    return c;
  }

  [[nodiscard]] double elastic_energy() const override {
    const ImageShifts s = ImageShifts::make(box_at(time_));
    const double* y = y_.data();
    const std::size_t n = n_;
    double e = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (auto p = list_.offsets[i]; p < list_.offsets[i + 1]; ++p) {
        const auto j = static_cast<std::size_t>(list_.partner[p]);
        const int c = list_.image[p];
        const double dx = y[j] - y[i] + s.x[c], dy = y[n + j] - y[n + i] + s.y[c],
                     dz = y[2 * n + j] - y[2 * n + i] + s.z[c];
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= 1.0) continue;
        e += elastic(model_, 1.0 - std::sqrt(r2));
      }
    for (std::size_t i = 0; i < n && bounded_; ++i)
      for (auto q = wlist_.offsets[i]; q < wlist_.offsets[i + 1]; ++q) {
        const WallContact c = wall_contact(i, static_cast<std::size_t>(q), time_, y);
        if (c.delta > 0.0) e += elastic(c.plane ? plane_model_ : site_model_, c.delta);
      }
    return e;
  }

  void write_restart(core::RestartSink& sink) const override {
    sink.real("dem.y", y_);  // the engine's own arrays, without copies
    sink.real("dem.f", f_);
    sink.real("dem.tq", tq_);
    sink.real("dem.damping", damping_);
    sink.real("dem.x_ref", x_ref_);
    sink.real("dem.le_shift", le_shift_);
    const double h = dp_ ? dp_->last_step() : 0.0;
    const std::vector<double> scalars = {time_, t_ref_, offset_ref_, set_.dt, h};
    sink.real("dem.scalars", scalars);
    // Narrow integer arrays go to the file as 64-bit integers.
    auto wide = [&sink](const char* name, const auto& v) {
      sink.integer(name, std::vector<std::int64_t>(v.begin(), v.end()));
    };
    sink.integer("dem.offsets", list_.offsets);
    wide("dem.partner", list_.partner);
    wide("dem.image", list_.image);
    wide("dem.active", active_);
    std::vector<std::int64_t> im(3 * n_);
    for (std::size_t i = 0; i < n_; ++i)
      for (int d = 0; d < 3; ++d) im[3 * i + d] = image_[i][d];
    sink.integer("dem.images", im);
    if (bounded_) {
      sink.integer("dem.wall_offsets", wlist_.offsets);
      wide("dem.wall_code", wlist_.code);
      wide("dem.wall_image", wlist_.image);
      wide("dem.wall_active", wactive_);
      sink.real("dem.wall_damping", wdamp_);
      std::vector<double> sx(site_x_ref_[0]);
      sx.insert(sx.end(), site_x_ref_[1].begin(), site_x_ref_[1].end());
      sink.real("dem.wall_site_x", sx);
      const std::vector<double> ref = {pose_ref_[0].x, pose_ref_[0].z, pose_ref_[1].x,
                                       pose_ref_[1].z, top_force_[0], top_force_[1]};
      sink.real("dem.wall_pose_ref", ref);
    }
    const std::vector<std::int64_t> counters = {counters_.events, counters_.collisions,
                                                counters_.steps, counters_.force_evaluations,
                                                builds_, counters_.wall_collisions};
    sink.integer("dem.counters", counters);
  }

  void restore(const core::ParticleState& state, const core::RestartExtra& extra) override {
    const auto it = extra.real.find("dem.y");
    if (it == extra.real.end()) {
      load_state(state);
      return;
    }
    if (state.size() != n_)
      throw core::SimulationError("dem: restore with " + std::to_string(state.size()) +
                                  " particles into an engine of " + std::to_string(n_));
    auto real = [&](const char* k) -> const std::vector<double>& {
      const auto f = extra.real.find(k);
      if (f == extra.real.end())
        throw core::SimulationError(std::string("dem: restart data lacks ") + k);
      return f->second;
    };
    auto integer = [&](const char* k) -> const std::vector<std::int64_t>& {
      const auto f = extra.integer.find(k);
      if (f == extra.integer.end())
        throw core::SimulationError(std::string("dem: restart data lacks ") + k);
      return f->second;
    };
    y_ = real("dem.y");
    f_ = real("dem.f");
    tq_ = real("dem.tq");
    damping_ = real("dem.damping");
    x_ref_ = real("dem.x_ref");
    le_shift_ = real("dem.le_shift");
    const auto& sc = real("dem.scalars");
    time_ = sc.at(0);
    t_ref_ = sc.at(1);
    offset_ref_ = sc.at(2);
    set_.dt = sc.at(3);
    // ... and come back narrowed to the engine's types.
    auto narrow = [&](const char* k, auto& out) {
      const auto& v = integer(k);
      out.assign(v.begin(), v.end());
    };
    list_.offsets = integer("dem.offsets");
    narrow("dem.partner", list_.partner);
    narrow("dem.image", list_.image);
    list_.r_list = 1.0 + set_.skin;
    narrow("dem.active", active_);
    const auto& im = integer("dem.images");
    for (std::size_t i = 0; i < n_; ++i)
      for (int d = 0; d < 3; ++d) image_[i][d] = static_cast<std::int32_t>(im.at(3 * i + d));
    const auto& cn = integer("dem.counters");
    counters_.events = cn.at(0);
    counters_.collisions = cn.at(1);
    counters_.steps = cn.at(2);
    counters_.force_evaluations = cn.at(3);
    builds_ = cn.at(4);
    counters_.wall_collisions = cn.size() > 5 ? cn[5] : 0;  // older checkpoints: no walls
    species_ = state.species;
    if (bounded_) {
      wlist_.offsets = integer("dem.wall_offsets");
      narrow("dem.wall_code", wlist_.code);
      narrow("dem.wall_image", wlist_.image);
      narrow("dem.wall_active", wactive_);
      wdamp_ = real("dem.wall_damping");
      const auto& sx = real("dem.wall_site_x");
      const std::size_t s0 = walls_.wall[0].x.size();
      if (sx.size() != s0 + walls_.wall[1].x.size() || wlist_.offsets.size() != n_ + 1 ||
          wlist_.image.size() != wlist_.entries() || wactive_.size() != wlist_.entries() ||
          wdamp_.size() != wlist_.entries())
        throw core::SimulationError("dem: inconsistent wall restart data");
      site_x_ref_[0].assign(sx.begin(), sx.begin() + static_cast<std::ptrdiff_t>(s0));
      site_x_ref_[1].assign(sx.begin() + static_cast<std::ptrdiff_t>(s0), sx.end());
      const auto& ref = real("dem.wall_pose_ref");
      if (ref.size() != 6) throw core::SimulationError("dem: inconsistent wall restart data");
      pose_ref_ = {WallPose{ref[0], ref[1]}, WallPose{ref[2], ref[3]}};
      top_force_ = {ref[4], ref[5]};
    }
    const std::size_t want = wall_dof_offset() + (loaded_ ? kWallDofs : 0);
    if (y_.size() != want || f_.size() != 3 * n_ || damping_.size() != list_.pairs())
      throw core::SimulationError("dem: inconsistent restart data");
    partition_rows();
    if (laws_.integrator == IntegratorKind::kDopri5) make_dopri(sc.at(4));
  }

 private:
  // ---- state ------------------------------------------------------------------------------
  void load_state(const core::ParticleState& st) {
    n_ = st.size();
    box_.length = {st.box.length[0], st.box.length[1], st.box.length[2]};
    box_.shear_rate = st.box.shear_rate;
    box0_ = st.box;
    bounded_ = st.box.bounded;
    gravity_ = set_.gravity;
    if (bounded_) {
      // Between walls there are no Lees-Edwards images: the list's displacements are absolute,
      // z is not periodic, and the walls' own motion enters the list's validity test.
      if (set_.walls.size() != 2)
        throw core::SimulationError("dem: a bounded state needs the scene's two walls");
      box_.shear_rate = 0.0;
      walls_ = WallGeometry::make(set_.walls, box_.length[0], box_.length[1],
                                  st.box.wall_shift_x);
      loaded_ = set_.top_loaded;
    }
    check_box(box_, 1.0 + set_.skin);
    time_ = st.time;
    t_ref_ = st.time;
    offset_ref_ = wrap_offset(st.box.le_offset);
    y_.assign(9 * n_, 0.0);
    for (std::size_t i = 0; i < n_; ++i)
      for (int d = 0; d < 3; ++d) {
        y_[d * n_ + i] = st.x[i][d];
        y_[(3 + d) * n_ + i] = st.v[i][d];
        y_[(6 + d) * n_ + i] = st.omega.empty() ? 0.0 : st.omega[i][d];
      }
    image_ = st.image.empty() ? std::vector<core::Int3>(n_, core::Int3::Zero()) : st.image;
    le_shift_ = st.le_shift_x.empty() ? std::vector<double>(n_, 0.0) : st.le_shift_x;
    species_ = st.species.empty() ? std::vector<std::uint8_t>(n_, 0) : st.species;
    list_ = {};
    active_.clear();
    damping_.clear();
    wlist_ = {};
    wactive_.clear();
    wdamp_.clear();
    f_.assign(3 * n_, 0.0);
    tq_.assign(3 * n_, 0.0);
    if (loaded_) {
      // The loaded wall starts where its sites were handed over, at rest, the spring unstretched
      // (the motor starts from the wall's position).
      y_.insert(y_.end(), {walls_.wall[1].shift_x, 0.0, 0.0, 0.0});
    }
    rebuild();
    if (laws_.integrator == IntegratorKind::kVerlet) {
      // Initial forces (no history yet: contacts present at t0 start here).
      const ForceStats st0 = compute<contact::SpringMode::kStep, false>(
          y_.data(), time_, f_.data(), tq_.data(), nullptr, 0.0);
      counters_.collisions += st0.new_contacts;
      ++counters_.force_evaluations;
      if (loaded_) {
        const core::Vec3 f = st0.wall_force[1] + drive_force(time_, y_.data());
        top_force_ = {f[0], f[2]};
      }
      check_overlap(st0, true);
    } else {
      check_overlap(update_history(), true);
      make_dopri(0.0);
    }
  }

  [[nodiscard]] double wrap_offset(double d) const {
    const double lx = box_.length[0];
    return d - lx * std::floor(d / lx + 0.5);  // into [-Lx/2, Lx/2)
  }
  [[nodiscard]] double offset_at(double t) const {
    return offset_ref_ + box_.shear_rate * box_.length[2] * (t - t_ref_);
  }
  [[nodiscard]] LeBox box_at(double t) const {
    LeBox b = box_;
    b.offset = offset_at(t);
    return b;
  }

  // ---- neighbour list ---------------------------------------------------------------------
  /// Wraps positions (LE-aware), rebuilds the list and carries the history over by (i, j).
  void rebuild() {
    const std::size_t n = n_;
    const double lx = box_.length[0], ly = box_.length[1], lz = box_.length[2];
    const double off = wrap_offset(offset_at(time_));
    double* y = y_.data();
    for (std::size_t i = 0; i < n; ++i) {
      double& x = y[i];
      double& yy = y[n + i];
      double& z = y[2 * n + i];
      const double kz = bounded_ ? 0.0 : std::floor((z + 0.5 * lz) / lz);
      if (kz != 0.0) {
        z -= kz * lz;
        x -= kz * off;
        y[3 * n + i] -= kz * box_.shear_rate * lz;
        image_[i][2] += static_cast<std::int32_t>(kz);
        le_shift_[i] += kz * off;
      }
      const double kx = std::floor((x + 0.5 * lx) / lx);
      x -= kx * lx;
      image_[i][0] += static_cast<std::int32_t>(kx);
      const double ky = std::floor((yy + 0.5 * ly) / ly);
      yy -= ky * ly;
      image_[i][1] += static_cast<std::int32_t>(ky);
    }
    offset_ref_ = off;
    t_ref_ = time_;
    LeBox b = box_;
    b.offset = off;
    // Between walls the list's z period is longer than the gap by more than the list's reach,
    // so that no pair is found across the (non-periodic) z faces.
    if (bounded_) {
      double zmax = 0.5 * lz;  // a loaded wall lets the grains rise above Lz/2
      for (std::size_t i = 0; i < n; ++i) zmax = std::max(zmax, std::abs(y[2 * n + i]));
      b.length[2] = 2.0 * zmax + 2.0 * (1.0 + set_.skin) + 1.0;
    }
    NeighbourList fresh = NeighbourList::build(y, y + n, y + 2 * n, n, b, 1.0 + set_.skin);
    // History transfer: rows are sorted by partner, so merge old and new rows.
    const std::size_t np = fresh.pairs();
    std::vector<std::uint8_t> act(np, 0);
    std::vector<double> damp(np, 0.0);
    std::vector<double> xi(kSpring ? 3 * np : 0, 0.0);
    carry_history(n, list_.offsets, list_.partner, active_, damping_, y_.data() + 9 * n,
                  fresh.offsets, fresh.partner, act, damp, xi);
    std::vector<double> wxi;
    if (bounded_) rebuild_wall_list(wxi);
    std::array<double, kWallDofs> dofs{};
    if (loaded_) std::copy(y_.end() - kWallDofs, y_.end(), dofs.begin());
    list_ = std::move(fresh);
    active_ = std::move(act);
    damping_ = std::move(damp);
    y_.resize(9 * n);
    if constexpr (kSpring) {
      y_.insert(y_.end(), xi.begin(), xi.end());
      y_.insert(y_.end(), wxi.begin(), wxi.end());
    }
    if (loaded_) y_.insert(y_.end(), dofs.begin(), dofs.end());
    x_ref_.assign(y_.begin(), y_.begin() + static_cast<std::ptrdiff_t>(3 * n));
    ++builds_;
    partition_rows();
  }

  /// Carries the contact history of an old list (CSR rows of keys sorted within each row: pair
  /// partners, or wall codes) over to a fresh list of the same rows: an entry whose key is in
  /// the same row of the old list, in contact there, keeps its flag, damping and spring (SoA,
  /// 3 x entries; old_xi holds the old list's springs).
  template <class Key>
  static void carry_history(std::size_t n, const std::vector<std::int64_t>& old_offsets,
                            const std::vector<Key>& old_keys,
                            const std::vector<std::uint8_t>& old_active,
                            const std::vector<double>& old_damping, const double* old_xi,
                            const std::vector<std::int64_t>& offsets, const std::vector<Key>& keys,
                            std::vector<std::uint8_t>& active, std::vector<double>& damping,
                            std::vector<double>& xi) {
    if (old_offsets.empty()) return;
    const std::size_t oe = old_keys.size(), ne = keys.size();
    for (std::size_t i = 0; i < n; ++i) {
      auto a = old_offsets[i];
      const auto ae = old_offsets[i + 1];
      for (auto p = offsets[i]; p < offsets[i + 1]; ++p) {
        while (a < ae && old_keys[a] < keys[p]) ++a;
        if (a < ae && old_keys[a] == keys[p] && old_active[a]) {
          active[p] = 1;
          damping[p] = old_damping[a];
          if constexpr (kSpring)
            for (std::size_t d = 0; d < 3; ++d) xi[d * ne + p] = old_xi[d * oe + a];
        }
      }
    }
  }

  /// Offset of the wall contacts' springs in y (after the pair springs).
  [[nodiscard]] std::size_t wall_xi_offset() const {
    return 9 * n_ + (kSpring ? 3 * list_.pairs() : 0);
  }

  /// Between walls, within rebuild() (positions wrapped, list_ still the old list): builds the
  /// wall list at time_ and carries the wall contacts' history over by (grain, code); their
  /// springs go to `wxi` (SoA, 3 x entries) for y.
  void rebuild_wall_list(std::vector<double>& wxi) {
    const std::size_t n = n_;
    const double* y = y_.data();
    const std::array<WallPose, 2> now = {pose(0, time_, y), pose(1, time_, y)};
    WallList fresh = WallList::build(y, y + n, y + 2 * n, n, walls_, now, set_.skin);
    const std::size_t ne = fresh.entries();
    std::vector<std::uint8_t> act(ne, 0);
    std::vector<double> damp(ne, 0.0);
    wxi.assign(kSpring ? 3 * ne : 0, 0.0);
    carry_history(n, wlist_.offsets, wlist_.code, wactive_, wdamp_, y + wall_xi_offset(),
                  fresh.offsets, fresh.code, act, damp, wxi);
    wlist_ = std::move(fresh);
    wactive_ = std::move(act);
    wdamp_ = std::move(damp);
    for (std::size_t w = 0; w < 2; ++w) {
      site_x_ref_[w].resize(walls_.wall[w].x.size());
      for (std::size_t k = 0; k < site_x_ref_[w].size(); ++k)
        site_x_ref_[w][k] = walls_.wrapped_x(w, k, now[w].x);
    }
    pose_ref_ = now;
  }

  /// The loaded top wall's degrees of freedom at the end of y: x, z (displacements), v_x, v_z.
  static constexpr std::size_t kWallDofs = 4;
  [[nodiscard]] std::size_t wall_dof_offset() const {
    return wall_xi_offset() + (kSpring ? 3 * wlist_.entries() : 0);
  }
  /// Pose of wall w at time t (a loaded top wall's from y).
  [[nodiscard]] WallPose pose(int w, double t, const double* y) const {
    if (w == 1 && loaded_) {
      const double* d = y + wall_dof_offset();
      return {d[0], d[1]};
    }
    return walls_.wall[static_cast<std::size_t>(w)].pose_at(t);
  }
  /// Velocity of wall w (a loaded top wall's from y).
  [[nodiscard]] core::Vec3 wall_velocity(int w, const double* y) const {
    if (w == 1 && loaded_) {
      const double* d = y + wall_dof_offset();
      return {d[2], 0.0, d[3]};
    }
    return {walls_.wall[static_cast<std::size_t>(w)].velocity_x, 0.0, 0.0};
  }
  /// Force on the loaded wall besides the grains' contacts: the spring along x (motor at
  /// shift + V0 t) and the load along -z.
  [[nodiscard]] core::Vec3 drive_force(double t, const double* y) const {
    const auto& top = walls_.wall[1];
    const double motor = top.shift_x + top.velocity_x * t;
    return {set_.spring_constant * (motor - y[wall_dof_offset()]), 0.0, -set_.top_load};
  }

  /// Geometry of wall-list entry q of grain i at time t from positions y: the unit vector k
  /// from the grain's centre towards the wall particle (or the backstop), the overlap delta
  /// (<= 0: apart), and which wall.
  struct WallContact {
    core::Vec3 k = core::Vec3::Zero();
    double delta = 0.0;
    int wall = 0;
    bool plane = false;
  };
  [[nodiscard]] WallContact wall_contact(std::size_t i, std::size_t q, double t,
                                         const double* y) const {
    const std::size_t n = n_;
    WallContact c;
    const std::int32_t code = wlist_.code[q];
    c.wall = code_wall(code);
    const auto& w = walls_.wall[static_cast<std::size_t>(c.wall)];
    const std::int32_t site = code_site(code);
    const WallPose p = pose(c.wall, t, y);
    if (site < 0) {
      c.plane = true;
      c.k = core::Vec3(0.0, 0.0, w.side);
      c.delta = 0.5 - w.side * (w.plane_z + p.z - y[2 * n + i]);
      return c;
    }
    const auto k = static_cast<std::size_t>(site);
    const std::uint8_t im = wlist_.image[q];
    const double dx = site_x_ref_[static_cast<std::size_t>(c.wall)][k] +
                      (p.x - pose_ref_[static_cast<std::size_t>(c.wall)].x) +
                      image_ix(im) * box_.length[0] - y[i];
    const double dy = w.y[k] + image_iy(im) * box_.length[1] - y[n + i];
    const double dz = w.z[k] + p.z - y[2 * n + i];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double reach = walls_.site_reach;
    if (r2 >= reach * reach) {
      c.delta = -1.0;
      return c;
    }
    const double r = std::sqrt(r2);
    c.k = core::Vec3(dx / r, dy / r, dz / r);
    c.delta = reach - r;
    return c;
  }

  /// Elastic energy of a contact of overlap d under `m`'s normal law.
  [[nodiscard]] static double elastic(const Model& m, double d) {
    if constexpr (std::is_same_v<Normal, contact::LinearNormal>)
      return 0.5 * m.normal.kn * d * d;
    else
      return 0.4 * m.normal.kn * d * d * std::sqrt(d);
  }

  /// The wall contacts of grain i (inside force_job's row loop; M as there): forces and torques
  /// added to (fi, ti), the springs in y's wall block (kStep) or their rates into dxi's wall
  /// block (kRate), the totals on each wall into st. kStep updates the history.
  template <contact::SpringMode M>
  void wall_forces(std::size_t i, double t, const double* y, double* dxi, double dt,
                   ForceStats& st, double* fi, double* ti) {
    const std::size_t n = n_;
    const std::size_t ne = wlist_.entries();
    double* xs = const_cast<double*>(y) + wall_xi_offset();
    double* rate = kSpring && dxi != nullptr ? dxi + 3 * list_.pairs() : nullptr;
    for (auto qq = wlist_.offsets[i]; qq < wlist_.offsets[i + 1]; ++qq) {
      const auto q = static_cast<std::size_t>(qq);
      const WallContact c = wall_contact(i, q, t, y);
      if (c.delta <= 0.0) {
        if constexpr (M == contact::SpringMode::kStep) {
          if (wactive_[q]) {
            wactive_[q] = 0;
            if constexpr (kSpring)
              for (std::size_t d = 0; d < 3; ++d) xs[d * ne + q] = 0.0;
          }
        } else if constexpr (kSpring) {
          if (rate != nullptr)
            for (std::size_t d = 0; d < 3; ++d) rate[d * ne + q] = 0.0;
        }
        continue;
      }
      const Model& law = c.plane ? plane_model_ : site_model_;
      core::Vec3 v = core::Vec3(y[3 * n + i], y[4 * n + i], y[5 * n + i]) - wall_velocity(c.wall, y);
      if constexpr (kSpin) {
        const core::Vec3 om(y[6 * n + i], y[7 * n + i], y[8 * n + i]);
        v -= 0.5 * c.k.cross(om);
      }
      double g;
      if (wactive_[q]) {
        g = wdamp_[q];
      } else {
        g = law.normal.impact_damping(c.k.dot(v));
        if constexpr (M == contact::SpringMode::kStep) {
          wactive_[q] = 1;
          wdamp_[q] = g;
          ++st.wall_new[static_cast<std::size_t>(c.wall)];
        }
      }
      core::Vec3 xi0 = core::Vec3::Zero();
      if constexpr (kSpring) xi0 = core::Vec3(xs[q], xs[ne + q], xs[2 * ne + q]);
      const contact::PairForce pf = law.template evaluate<M>(c.k, c.delta, v, g, xi0, dt);
      if constexpr (kSpring) {
        if constexpr (M == contact::SpringMode::kStep) {
          for (std::size_t d = 0; d < 3; ++d) xs[d * ne + q] = pf.xi[static_cast<int>(d)];
        } else if (rate != nullptr) {
          for (std::size_t d = 0; d < 3; ++d) rate[d * ne + q] = pf.xi[static_cast<int>(d)];
        }
      }
      const core::Vec3 on_wall = pf.fn * c.k - pf.ft;
      for (int d = 0; d < 3; ++d) fi[d] -= on_wall[d];
      if constexpr (kSpin) {
        const core::Vec3 tau = 0.5 * c.k.cross(pf.ft);
        for (int d = 0; d < 3; ++d) ti[d] += tau[d];
      }
      st.wall_force[static_cast<std::size_t>(c.wall)] += on_wall;
      if (c.delta > st.max_wall_overlap) {
        st.max_wall_overlap = c.delta;
        st.worst_wall = qq;
      }
    }
  }

  void partition_rows() {
    const int t = set_.threads;
    bounds_.assign(static_cast<std::size_t>(t) + 1, 0);
    const auto total = static_cast<double>(list_.pairs());
    std::size_t row = 0;
    for (int k = 1; k < t; ++k) {
      const auto target = static_cast<std::int64_t>(total * k / t);
      while (row < n_ && list_.offsets[row] < target) ++row;
      bounds_[static_cast<std::size_t>(k)] = row;
    }
    bounds_[static_cast<std::size_t>(t)] = n_;
    buffers_.resize(static_cast<std::size_t>(t > 1 ? t : 0));
    shortlists_.resize(static_cast<std::size_t>(t));
    while (lane_scratch_.size() < static_cast<std::size_t>(t))
      lane_scratch_.push_back(std::make_unique<LaneScratch>());
    x_short_ref_.resize(3 * n_);
    short_valid_ = false;  // the shortlists index the list
    for (auto& b : buffers_) b.assign(6 * n_, 0.0);
  }

  /// Largest non-affine displacement since the last build, squared (NaN-safe: +inf).
  [[nodiscard]] double max_displacement2(const double* y, double t) const {
    return max_displacement2(y, t, 0, n_);
  }
  /// The same over particles [a, b).
  [[nodiscard]] double max_displacement2(const double* y, double t, std::size_t a,
                                         std::size_t b) const {
    return max_displacement2(y, t, a, b, x_ref_.data(), t_ref_);
  }
  /// The same against positions `ref` taken at t_ref.
  [[nodiscard]] double max_displacement2(const double* y, double t, std::size_t a, std::size_t b,
                                         const double* ref, double t_ref) const {
    const std::size_t n = n_;
    const double shear_t = box_.shear_rate * (t - t_ref);
    double m = 0.0;
    for (std::size_t i = a; i < b; ++i) {
      const double dx = y[i] - ref[i] - shear_t * ref[2 * n + i];
      const double dy = y[n + i] - ref[n + i], dz = y[2 * n + i] - ref[2 * n + i];
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (!(d2 <= m)) m = std::isfinite(d2) ? d2 : std::numeric_limits<double>::infinity();
    }
    return m;
  }
  [[nodiscard]] bool list_invalid(double dmax, double t) const {
    return list_invalid(dmax, t, t_ref_, bounded_ ? wall_travel(t) : 0.0);
  }
  /// The same for a list built at t_ref, with the walls' travel since then (wall_travel(t); the
  /// thread team's members take it from member 0, which computes it before a barrier, so that
  /// none reads the wall data while member 0 rebuilds). Between walls a wall particle not
  /// listed was farther than the skin from contact, and it approaches a grain by at most dmax
  /// plus its wall's travel.
  [[nodiscard]] bool list_invalid(double dmax, double t, double t_ref, double travel) const {
    return stale(dmax, t, t_ref, set_.skin) || (bounded_ && dmax + travel >= set_.skin);
  }
  /// The farthest any wall has moved since the list was built (the walls' poses at t).
  [[nodiscard]] double wall_travel(double t) const {
    double m = 0.0;
    for (int w = 0; w < 2; ++w) {
      const WallPose p = pose(w, t, y_.data());
      const WallPose& r = pose_ref_[static_cast<std::size_t>(w)];
      m = std::max(m, std::abs(p.x - r.x) + std::abs(p.z - r.z));
    }
    return m;
  }
  /// A list of the pairs closer than 1 + skin at t_ref may miss a touching pair at t, once the
  /// largest non-affine displacement since then is dmax (each pair end moves by at most dmax,
  /// and the shear shifts pairs within 1 + skin of each other by at most that times the strain).
  [[nodiscard]] bool stale(double dmax, double t, double t_ref, double skin) const {
    return 2.0 * dmax + box_.shear_rate * (1.0 + skin) * (t - t_ref) >= skin;
  }

  // ---- forces -----------------------------------------------------------------------------
  /// One force evaluation at positions/velocities y and time t. kStep: velocity Verlet (the
  /// history in active_/damping_/y's spring block is updated, dt = step). kRate: ODE stage
  /// (history read only, d xi/dt into dxi). kVirial also sums r_ij (x) F_ij.
  template <contact::SpringMode M, bool kVirial>
  ForceStats compute(const double* y, double t, double* f, double* tq, double* dxi, double dt) {
    std::vector<ForceStats> stats(static_cast<std::size_t>(set_.threads));
    const ImageShifts sh = ImageShifts::make(box_at(t));
    auto job = [&](int tid) {
      force_job<M, kVirial>(tid, sh, t, y, f, tq, dxi, dt, stats[static_cast<std::size_t>(tid)]);
    };
    team_->run(job);
    return reduce_stats<kVirial>(stats, tq);
  }

  /// Member `tid`'s part of one force evaluation (see compute()), inside a team job: its rows of
  /// the list into its buffer, a barrier, then the sum of all buffers for its own particles.
  /// kShort: only the pairs of the member's shortlist (valid; see Shortlist), in list order.
  /// Between walls each row also takes its grain's wall contacts and weight (t: the time).
  template <contact::SpringMode M, bool kVirial, bool kShort = false>
  void force_job(int tid, const ImageShifts& sh, double t, const double* y, double* f, double* tq,
                 double* dxi, double dt, ForceStats& st) {
    const std::size_t n = n_;
    const std::size_t np = list_.pairs();
    const int nt = set_.threads;
    double* xi_store = const_cast<double*>(y) + 9 * n;  // kStep writes springs in place
    double* out_f = nt == 1 ? f : buffers_[static_cast<std::size_t>(tid)].data();
    double* out_t = nt == 1 ? tq : buffers_[static_cast<std::size_t>(tid)].data() + 3 * n;
    std::fill(out_f, out_f + 3 * n, 0.0);
    if constexpr (kSpin) std::fill(out_t, out_t + 3 * n, 0.0);
    const std::size_t r0 = bounds_[static_cast<std::size_t>(tid)];
    const std::size_t r1 = bounds_[static_cast<std::size_t>(tid) + 1];
    const auto [px, py, pz, pvx, pvy, pvz, pwx, pwy, pwz, fx, fy, fz, tx, ty, tz] =
        ForceColumns(y, out_f, out_t, n);
    const std::int32_t* partner = list_.partner.data();
    const std::uint8_t* image = list_.image.data();
    const Shortlist& sl = shortlists_[static_cast<std::size_t>(tid)];
    if constexpr (M == contact::SpringMode::kStep && kShort && !kVirial) {
      if (kernel_ != ForceKernel::kPairwise) {
        verlet_rows(tid, sh, t, y, out_f, out_t, dt, st);
        sum_buffers(tid, f, tq);
        return;
      }
    }
    for (std::size_t i = r0; i < r1; ++i) {
      const double xi_ = px[i], yi = py[i], zi = pz[i];
      double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
      const auto qb = kShort ? sl.offsets[i - r0] : list_.offsets[i];
      const auto qe = kShort ? sl.offsets[i - r0 + 1] : list_.offsets[i + 1];
      for (auto q = qb; q < qe; ++q) {
        const auto p = kShort ? sl.pairs[static_cast<std::size_t>(q)] : q;
        const auto j = static_cast<std::size_t>(partner[p]);
        const int c = image[p];
        const double dx = px[j] + sh.x[c] - xi_;
        const double dy = py[j] + sh.y[c] - yi;
        const double dz = pz[j] + sh.z[c] - zi;
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= 1.0) {
          if constexpr (M == contact::SpringMode::kStep) {
            if (active_[p]) {
              active_[p] = 0;
              if constexpr (kSpring)
                for (int d = 0; d < 3; ++d) xi_store[d * np + p] = 0.0;
            }
          } else if constexpr (kSpring) {
            for (int d = 0; d < 3; ++d) dxi[d * np + p] = 0.0;
          }
          continue;
        }
        const double r = std::sqrt(r2);
        const double inv = 1.0 / r;
        const core::Vec3 k(dx * inv, dy * inv, dz * inv);
        const double delta = 1.0 - r;
        core::Vec3 v(pvx[i] - pvx[j] - sh.vx[c], pvy[i] - pvy[j], pvz[i] - pvz[j]);
        if constexpr (kSpin) {
          const core::Vec3 ws(pwx[i] + pwx[j], pwy[i] + pwy[j], pwz[i] + pwz[j]);
          v -= 0.5 * k.cross(ws);
        }
        double g;
        if (active_[p]) {
          g = damping_[p];
        } else {
          g = model_.normal.impact_damping(k.dot(v));
          if constexpr (M == contact::SpringMode::kStep) {
            active_[p] = 1;
            damping_[p] = g;
            ++st.new_contacts;
          }
        }
        core::Vec3 xi0 = core::Vec3::Zero();
        if constexpr (kSpring)
          xi0 = core::Vec3(xi_store[p], xi_store[np + p], xi_store[2 * np + p]);
        const contact::PairForce pf = model_.template evaluate<M>(k, delta, v, g, xi0, dt);
        if constexpr (kSpring) {
          if constexpr (M == contact::SpringMode::kStep) {
            for (int d = 0; d < 3; ++d) xi_store[d * np + p] = pf.xi[d];
          } else {
            for (int d = 0; d < 3; ++d) dxi[d * np + p] = pf.xi[d];
          }
        }
        // Force on j: F_n k - F_t; on i: the opposite.
        const double fjx = pf.fn * k[0] - pf.ft[0];
        const double fjy = pf.fn * k[1] - pf.ft[1];
        const double fjz = pf.fn * k[2] - pf.ft[2];
        fxi -= fjx;
        fyi -= fjy;
        fzi -= fjz;
        fx[j] += fjx;
        fy[j] += fjy;
        fz[j] += fjz;
        if constexpr (kSpin) {
          const core::Vec3 tau = 0.5 * k.cross(pf.ft);
          txi += tau[0];
          tyi += tau[1];
          tzi += tau[2];
          tx[j] += tau[0];
          ty[j] += tau[1];
          tz[j] += tau[2];
        }
        if constexpr (kVirial) {
          const core::Vec3 d(dx, dy, dz), fj(fjx, fjy, fjz);
          st.virial += d * fj.transpose();
        }
        if (delta > st.max_overlap) {
          st.max_overlap = delta;
          st.worst_pair = p;
        }
      }
      if (bounded_) {
        double fw[3] = {gravity_[0], gravity_[1], gravity_[2]}, tw[3] = {0.0, 0.0, 0.0};
        wall_forces<M>(i, t, y, dxi, dt, st, fw, tw);
        fxi += fw[0];
        fyi += fw[1];
        fzi += fw[2];
        txi += tw[0];
        tyi += tw[1];
        tzi += tw[2];
      }
      fx[i] += fxi;
      fy[i] += fyi;
      fz[i] += fzi;
      if constexpr (kSpin) {
        tx[i] += txi;
        ty[i] += tyi;
        tz[i] += tzi;
      }
    }
    sum_buffers(tid, f, tq);
  }

  /// The end of force_job on several threads: a barrier, then each member sums the thread
  /// buffers for its own particles (particle_range), in thread order (fixed): reproducible for
  /// a fixed count, and the member's Verlet kick that follows needs no barrier.
  void sum_buffers(int tid, double* f, double* tq) {
    const std::size_t n = n_;
    const int nt = set_.threads;
    if (nt > 1) {
      team_->sync();
      // Buffer by buffer (contiguous, vectorised loops), the same sums as 0 + b_0 + b_1 + ...
      const auto [a, b] = particle_range(tid);
      for (std::size_t comp = 0; comp < (kSpin ? 6u : 3u); ++comp) {
        double* out = comp < 3 ? f + comp * n : tq + (comp - 3) * n;
        const double* b0 = buffers_[0].data() + comp * n;
        for (std::size_t i = a; i < b; ++i) out[i] = 0.0 + b0[i];
        for (int u = 1; u < nt; ++u) {
          const double* bu = buffers_[static_cast<std::size_t>(u)].data() + comp * n;
          for (std::size_t i = a; i < b; ++i) out[i] += bu[i];
        }
      }
    }
  }

  /// force_job's rows for a velocity Verlet step on the member's shortlist (kStep, kShort).
  /// In a dense packing most shortlisted pairs do not touch (about 6 per grain against 1.6
  /// contacts at phi = 0.586), so the shortlist goes by in chunks: the distances of a chunk's
  /// pairs first, the touching ones kept in order (no branch on a test that is true a quarter
  /// of the time); then those contacts four at a time (verlet_contact.hpp); then their forces
  /// applied in list order as the pairwise loop does: the same sums in the same order, the
  /// history updated, and a row's wall contacts and weight after its pairs.
  void verlet_rows(int tid, const ImageShifts& sh, double t, const double* y, double* fo,
                   double* to, double dt, ForceStats& st) {
    constexpr int kChunk = LaneScratch::kChunk;
    const std::size_t n = n_;
    const std::size_t np = list_.pairs();
    double* xi_store = const_cast<double*>(y) + 9 * n;
    const std::size_t r0 = bounds_[static_cast<std::size_t>(tid)];
    const std::size_t r1 = bounds_[static_cast<std::size_t>(tid) + 1];
    const auto [px, py, pz, pvx, pvy, pvz, pwx, pwy, pwz, fx, fy, fz, tx, ty, tz] =
        ForceColumns(y, fo, to, n);
    const Shortlist& sl = shortlists_[static_cast<std::size_t>(tid)];
    const std::int64_t total = static_cast<std::int64_t>(sl.pairs.size());
    LaneScratch& ls = *lane_scratch_[static_cast<std::size_t>(tid)];
    auto& in = ls.in;
    auto& out = ls.out;
    double acc[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // the open row's own sums
    auto finish_row = [&](std::size_t i) {
      if (bounded_) {
        double fw[3] = {gravity_[0], gravity_[1], gravity_[2]}, tw[3] = {0.0, 0.0, 0.0};
        wall_forces<contact::SpringMode::kStep>(i, t, y, nullptr, dt, st, fw, tw);
        for (int d = 0; d < 3; ++d) {
          acc[d] += fw[d];
          acc[3 + d] += tw[d];
        }
      }
      fx[i] += acc[0];
      fy[i] += acc[1];
      fz[i] += acc[2];
      if constexpr (kSpin) {
        tx[i] += acc[3];
        ty[i] += acc[4];
        tz[i] += acc[5];
      }
      for (double& a : acc) a = 0.0;
    };
    std::size_t open = r0;  // the row whose own sums are open
    for (std::int64_t q0 = 0; q0 < total; q0 += kChunk) {
      const std::int64_t qe = std::min(total, q0 + kChunk);
      int m = 0;
      for (std::int64_t qq = q0; qq < qe; ++qq) {
        const auto q = static_cast<std::size_t>(qq);
        const auto p = static_cast<std::size_t>(sl.pairs[q]);
        const auto row = static_cast<std::size_t>(sl.row[q]);
        const auto j = static_cast<std::size_t>(sl.partner[q]);
        const int c = sl.image[q];
        const double dx = px[j] + sh.x[c] - px[row];
        const double dy = py[j] + sh.y[c] - py[row];
        const double dz = pz[j] + sh.z[c] - pz[row];
        const bool apart = dx * dx + dy * dy + dz * dz >= 1.0;
        ls.p[m] = p;
        ls.i[m] = row;
        ls.j[m] = j;
        ls.c[m] = c;
        in.dx[m] = dx;
        in.dy[m] = dy;
        in.dz[m] = dz;
        m += apart ? 0 : 1;
        if (apart & (active_[p] != 0)) {  // a contact that ended (rare)
          active_[p] = 0;
          if constexpr (kSpring)
            for (std::size_t d = 0; d < 3; ++d) xi_store[d * np + p] = 0.0;
        }
      }
      bool fresh = false;  // a new contact in the chunk
      for (int k = 0; k < m; ++k) {
        const std::size_t i = ls.i[k], j = ls.j[k], p = ls.p[k];
        const int c = ls.c[k];
        in.vx[k] = pvx[i] - pvx[j] - sh.vx[c];
        in.vy[k] = pvy[i] - pvy[j];
        in.vz[k] = pvz[i] - pvz[j];
        if constexpr (kSpin) {
          in.wx[k] = pwx[i] + pwx[j];
          in.wy[k] = pwy[i] + pwy[j];
          in.wz[k] = pwz[i] + pwz[j];
        }
        if constexpr (kSpring) {
          in.sx[k] = xi_store[p];
          in.sy[k] = xi_store[np + p];
          in.sz[k] = xi_store[2 * np + p];
        }
        const bool was = active_[p] != 0;
        in.g[k] = was ? damping_[p] : 0.0;  // a new contact's: from its impact speed, below
        fresh |= !was;
      }
      const int padded = (m + 3) & ~3;
      for (int k = m; k < padded; ++k) {  // touching dummies, ignored
        in.dx[k] = 0.5;
        in.dy[k] = in.dz[k] = in.vx[k] = in.vy[k] = in.vz[k] = in.wx[k] = in.wy[k] = in.wz[k] = 0.0;
        in.sx[k] = in.sy[k] = in.sz[k] = in.g[k] = 0.0;
      }
      if (kernel_ == ForceKernel::kAvx2)
        contact::verlet_lanes_avx2(model_, in, out, padded, dt);
      else
        contact::verlet_lanes_portable(model_, in, out, padded, dt);
      if (fresh) {
        for (int k = 0; k < m; ++k) {
          const std::size_t p = ls.p[k];
          if (active_[p]) continue;
          in.g[k] = model_.normal.impact_damping(out.vn[k]);
          contact::verlet_contacts<double>(model_, in, out, k, dt);  // the same as its lane
          active_[p] = 1;
          damping_[p] = in.g[k];
          ++st.new_contacts;
        }
      }
      for (int k = 0; k < m; ++k) {
        const std::size_t i = ls.i[k], j = ls.j[k], p = ls.p[k];
        while (open < i) finish_row(open++);
        if constexpr (kSpring) {
          xi_store[p] = out.nx[k];
          xi_store[np + p] = out.ny[k];
          xi_store[2 * np + p] = out.nz[k];
        }
        acc[0] -= out.fx[k];
        acc[1] -= out.fy[k];
        acc[2] -= out.fz[k];
        fx[j] += out.fx[k];
        fy[j] += out.fy[k];
        fz[j] += out.fz[k];
        if constexpr (kSpin) {
          acc[3] += out.tx[k];
          acc[4] += out.ty[k];
          acc[5] += out.tz[k];
          tx[j] += out.tx[k];
          ty[j] += out.ty[k];
          tz[j] += out.tz[k];
        }
        if (out.delta[k] > st.max_overlap) {
          st.max_overlap = out.delta[k];
          st.worst_pair = static_cast<std::int64_t>(p);
        }
      }
    }
    while (open < r1) finish_row(open++);
  }

  /// Totals of the members' statistics (max overlap, new contacts, virial); clears the torques
  /// of models without spin.
  template <bool kVirial>
  ForceStats reduce_stats(const std::vector<ForceStats>& stats, double* tq) {
    if constexpr (!kSpin) std::fill(tq, tq + 3 * n_, 0.0);
    ForceStats total;
    for (const auto& s : stats) {
      if (s.max_overlap > total.max_overlap) {
        total.max_overlap = s.max_overlap;
        total.worst_pair = s.worst_pair;
      }
      total.new_contacts += s.new_contacts;
      if constexpr (kVirial) total.virial += s.virial;
      total.add_walls(s);
      if (s.max_wall_overlap > total.max_wall_overlap) {
        total.max_wall_overlap = s.max_wall_overlap;
        total.worst_wall = s.worst_wall;
      }
    }
    last_max_overlap_ = total.deepest();
    return total;
  }

  /// Margin of the shortlists (see Shortlist), a tenth of the list's skin.
  [[nodiscard]] double short_margin() const { return 0.1 * set_.skin; }
  [[nodiscard]] bool short_invalid(double dmax, double t, double t_short) const {
    return stale(dmax, t, t_short, short_margin());
  }

  /// Builds member tid's shortlist from positions y at time t, and records its own particles'
  /// positions for the validity test. A listed pair left out is apart by more than the margin:
  /// its contact history is cleared here, as the whole-list loop would do in this step.
  void build_shortlist(int tid, const double* y, double t) {
    const std::size_t n = n_;
    const std::size_t np = list_.pairs();
    const std::size_t r0 = bounds_[static_cast<std::size_t>(tid)];
    const std::size_t r1 = bounds_[static_cast<std::size_t>(tid) + 1];
    const ImageShifts sh = ImageShifts::make(box_at(t));
    const double cut = 1.0 + short_margin();
    const double cut2 = cut * cut;
    double* xi_store = y_.data() + 9 * n;
    Shortlist& sl = shortlists_[static_cast<std::size_t>(tid)];
    sl.offsets.assign(r1 - r0 + 1, 0);
    sl.pairs.clear();
    sl.row.clear();
    sl.partner.clear();
    sl.image.clear();
    for (std::size_t i = r0; i < r1; ++i) {
      for (auto p = list_.offsets[i]; p < list_.offsets[i + 1]; ++p) {
        const auto j = static_cast<std::size_t>(list_.partner[p]);
        const int c = list_.image[p];
        const double dx = y[j] + sh.x[c] - y[i];
        const double dy = y[n + j] + sh.y[c] - y[n + i];
        const double dz = y[2 * n + j] + sh.z[c] - y[2 * n + i];
        if (dx * dx + dy * dy + dz * dz < cut2) {
          sl.pairs.push_back(p);
          sl.row.push_back(static_cast<std::int32_t>(i));
          sl.partner.push_back(static_cast<std::int32_t>(j));
          sl.image.push_back(static_cast<std::uint8_t>(c));
        } else if (active_[static_cast<std::size_t>(p)]) {
          active_[static_cast<std::size_t>(p)] = 0;
          if constexpr (kSpring)
            for (std::size_t d = 0; d < 3; ++d) xi_store[d * np + static_cast<std::size_t>(p)] = 0.0;
        }
      }
      sl.offsets[i - r0 + 1] = static_cast<std::int64_t>(sl.pairs.size());
    }
    const auto [a, b] = particle_range(tid);
    for (std::size_t d = 0; d < 3; ++d)
      for (std::size_t i = a; i < b; ++i) x_short_ref_[d * n + i] = y[d * n + i];
  }

  /// The particles member `tid` integrates and whose force sums it forms: [a, b).
  [[nodiscard]] std::pair<std::size_t, std::size_t> particle_range(int tid) const {
    const auto nt = static_cast<std::size_t>(set_.threads);
    const auto t = static_cast<std::size_t>(tid);
    return {n_ * t / nt, n_ * (t + 1) / nt};
  }

  /// After an accepted Dormand-Prince step: start new contacts (G_n from the current normal
  /// speed), clear ended ones, project springs onto the Coulomb cone. Returns the statistics;
  /// changed > 0 when the right-hand side or y changed.
  ForceStats update_history() {
    const std::size_t n = n_;
    const std::size_t np = list_.pairs();
    const ImageShifts sh = ImageShifts::make(box_at(time_));
    double* y = y_.data();
    double* xs = y + 9 * n;
    ForceStats st;
    for (std::size_t i = 0; i < n; ++i) {
      for (auto p = list_.offsets[i]; p < list_.offsets[i + 1]; ++p) {
        const auto j = static_cast<std::size_t>(list_.partner[p]);
        const int c = list_.image[p];
        const double dx = y[j] + sh.x[c] - y[i], dy = y[n + j] + sh.y[c] - y[n + i],
                     dz = y[2 * n + j] + sh.z[c] - y[2 * n + i];
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= 1.0) {
          if (active_[p]) {
            active_[p] = 0;
            ++st.changed;
            if constexpr (kSpring)
              for (int d = 0; d < 3; ++d) xs[d * np + p] = 0.0;
          }
          continue;
        }
        const double r = std::sqrt(r2);
        const core::Vec3 k(dx / r, dy / r, dz / r);
        const double delta = 1.0 - r;
        if (delta > st.max_overlap) {
          st.max_overlap = delta;
          st.worst_pair = p;
        }
        core::Vec3 v(y[3 * n + i] - y[3 * n + j] - sh.vx[c], y[4 * n + i] - y[4 * n + j],
                     y[5 * n + i] - y[5 * n + j]);
        if constexpr (kSpin) {
          const core::Vec3 ws(y[6 * n + i] + y[6 * n + j], y[7 * n + i] + y[7 * n + j],
                              y[8 * n + i] + y[8 * n + j]);
          v -= 0.5 * k.cross(ws);
        }
        if (!active_[p]) {
          active_[p] = 1;
          damping_[p] = model_.normal.impact_damping(k.dot(v));
          ++st.new_contacts;
          ++st.changed;
        }
        if constexpr (kSpring) {
          const core::Vec3 xi0(xs[p], xs[np + p], xs[2 * np + p]);
          const auto pf = model_.template evaluate<contact::SpringMode::kStep>(
              k, delta, v, damping_[p], xi0, 0.0);
          if (pf.xi != xi0) {
            for (int d = 0; d < 3; ++d) xs[d * np + p] = pf.xi[d];
            ++st.changed;
          }
        }
      }
    }
    if (bounded_) update_wall_history(st);
    last_max_overlap_ = st.deepest();
    return st;
  }

  /// update_history() for the wall contacts; also sums the contact forces on the walls at
  /// time_ into st (the step's impulse for the observers).
  void update_wall_history(ForceStats& st) {
    const std::size_t n = n_;
    const std::size_t ne = wlist_.entries();
    double* y = y_.data();
    double* xs = y + wall_xi_offset();
    for (std::size_t i = 0; i < n; ++i)
      for (auto qq = wlist_.offsets[i]; qq < wlist_.offsets[i + 1]; ++qq) {
        const auto q = static_cast<std::size_t>(qq);
        const WallContact c = wall_contact(i, q, time_, y);
        if (c.delta <= 0.0) {
          if (wactive_[q]) {
            wactive_[q] = 0;
            ++st.changed;
            if constexpr (kSpring)
              for (std::size_t d = 0; d < 3; ++d) xs[d * ne + q] = 0.0;
          }
          continue;
        }
        if (c.delta > st.max_wall_overlap) {
          st.max_wall_overlap = c.delta;
          st.worst_wall = qq;
        }
        const Model& law = c.plane ? plane_model_ : site_model_;
        core::Vec3 v =
            core::Vec3(y[3 * n + i], y[4 * n + i], y[5 * n + i]) - wall_velocity(c.wall, y);
        if constexpr (kSpin) v -= 0.5 * c.k.cross(core::Vec3(y[6 * n + i], y[7 * n + i], y[8 * n + i]));
        if (!wactive_[q]) {
          wactive_[q] = 1;
          wdamp_[q] = law.normal.impact_damping(c.k.dot(v));
          ++st.wall_new[static_cast<std::size_t>(c.wall)];
          ++st.changed;
        }
        core::Vec3 xi0 = core::Vec3::Zero();
        if constexpr (kSpring) xi0 = core::Vec3(xs[q], xs[ne + q], xs[2 * ne + q]);
        const auto pf = law.template evaluate<contact::SpringMode::kStep>(c.k, c.delta, v,
                                                                          wdamp_[q], xi0, 0.0);
        if constexpr (kSpring) {
          if (pf.xi != xi0) {
            for (std::size_t d = 0; d < 3; ++d) xs[d * ne + q] = pf.xi[static_cast<int>(d)];
            ++st.changed;
          }
        }
        st.wall_force[static_cast<std::size_t>(c.wall)] += pf.fn * c.k - pf.ft;
      }
  }

  /// Hands each wall's impulse over the step that ended at t (force times h) to the observers.
  void report_wall_impulse(const ForceStats& st, double t, double h) {
    counters_.wall_collisions += st.wall_new[0] + st.wall_new[1];
    const double* y = y_.data();
    for (int w = 0; w < 2; ++w) {
      core::WallImpulse r;
      r.t = t;
      r.dt = h;
      r.wall = w;
      r.impulse = st.wall_force[static_cast<std::size_t>(w)] * h;
      r.wall_velocity = wall_velocity(w, y);
      const WallPose p = pose(w, t, y);
      r.position = core::Vec3(p.x, 0.0, p.z);
      r.new_contacts = st.wall_new[static_cast<std::size_t>(w)];
      if (w == 1 && loaded_) {
        r.driven = true;
        r.spring_force = drive_force(t, y)[0];
      }
      for (auto* o : observers_) o->on_wall_impulse(r);
    }
  }

  // ---- integrators ------------------------------------------------------------------------
  /// Steps per team job of velocity Verlet (and between two polls for a stop request).
  static constexpr std::int64_t kVerletBlock = 64;

  /// `count` velocity-Verlet steps of size h, as one job of the thread team. In each step each
  /// member kicks and drifts its own particles; after a barrier every member takes the same
  /// decision on the list from all members' displacements, and when it must be rebuilt member 0
  /// does so between two barriers; the members compute the forces (force_job, one barrier), and
  /// each sums the forces of its own particles and kicks them. Two barriers per step (three on
  /// a rebuild), no serial part; one member runs the same operations without barriers.
  void verlet_steps(std::int64_t count, double h) {
    const std::size_t n = n_;
    const double hh = 0.5 * h, inv_i = 1.0 / set_.inertia;
    const int nt = set_.threads;
    std::vector<ForceStats> stats(static_cast<std::size_t>(nt));
    std::vector<double> d2(static_cast<std::size_t>(nt), 0.0), ds2(d2);
    double travel = 0.0;  // the walls' travel since the list's build, from member 0
    // Outcome, written by member 0 only: the steps done, new contacts, a failure.
    std::int64_t done = 0, new_contacts = 0;
    bool non_finite = false, too_deep = false;
    ForceStats failed;
    double t_fail = 0.0;
    std::exception_ptr error;
    const double t0 = time_;
    auto job = [&](int tid) {
      const auto [a, b] = particle_range(tid);
      double t_new = t0;
      // The list's build time, read only where no member can be rebuilding (at the start and
      // after a rebuild's barrier), so that every member takes the same decision; the same
      // for the shortlists (kept locally, written back by member 0 at the end).
      double t_ref = t_ref_;
      bool short_ok = short_valid_;
      double t_short = t_short_;
      for (std::int64_t step = 0; step < count; ++step) {
        t_new += h;  // every member accumulates the same sums as time_
        double* y = y_.data();
        if (loaded_ && tid == 0) {
          // The loaded wall's first half kick and drift (member 0; the others read its pose
          // only after the barrier below).
          double* dof = y + wall_dof_offset();
          const double inv_m = 1.0 / set_.top_mass;
          dof[2] += hh * inv_m * top_force_[0];
          dof[3] += hh * inv_m * top_force_[1];
          dof[0] += h * dof[2];
          dof[1] += h * dof[3];
        }
        for (std::size_t d = 0; d < 3; ++d)
          for (std::size_t i = a; i < b; ++i) {
            const std::size_t q = d * n + i;
            y[3 * n + q] += hh * f_[q];
            y[q] += h * y[3 * n + q];
          }
        if constexpr (kSpin)
          for (std::size_t d = 0; d < 3; ++d)
            for (std::size_t i = a; i < b; ++i) y[6 * n + d * n + i] += hh * inv_i * tq_[d * n + i];
        // (Separate passes: one pass per particle over all of this ran 5 % slower.)
        d2[static_cast<std::size_t>(tid)] = max_displacement2(y, t_new, a, b);
        ds2[static_cast<std::size_t>(tid)] =
            short_ok ? max_displacement2(y, t_new, a, b, x_short_ref_.data(), t_short) : 0.0;
        if (bounded_ && tid == 0) travel = wall_travel(t_new);
        team_->sync();
        double m = 0.0, ms = 0.0;
        for (const double v : d2) m = std::max(m, v);  // +inf stays: NaN-safe per member
        for (const double v : ds2) ms = std::max(ms, v);
        if (!std::isfinite(m)) {
          if (tid == 0) {
            non_finite = true;
            t_fail = t_new;
          }
          return;  // every member sees the same m
        }
        if (list_invalid(std::sqrt(m), t_new, t_ref, travel)) {
          if (tid == 0) {
            time_ = t_new;
            try {  // a job must not throw: the error is rethrown after the team's run
              rebuild();  // moves y_, changes the rows and buffers
            } catch (...) {
              error = std::current_exception();
            }
          }
          team_->sync();
          if (error) return;
          y = y_.data();
          t_ref = t_ref_;
          short_ok = false;
        }
        if (!short_ok || short_invalid(std::sqrt(ms), t_new, t_short)) {
          build_shortlist(tid, y, t_new);  // the member's own rows and particles: no barrier
          short_ok = true;
          t_short = t_new;
        }
        ForceStats& st = stats[static_cast<std::size_t>(tid)];
        st = ForceStats{};
        const ImageShifts sh = ImageShifts::make(box_at(t_new));
        force_job<contact::SpringMode::kStep, false, true>(tid, sh, t_new, y, f_.data(),
                                                           tq_.data(), nullptr, h, st);
        for (std::size_t d = 0; d < 3; ++d)
          for (std::size_t i = a; i < b; ++i) y[3 * n + d * n + i] += hh * f_[d * n + i];
        if constexpr (kSpin)
          for (std::size_t d = 0; d < 3; ++d)
            for (std::size_t i = a; i < b; ++i) y[6 * n + d * n + i] += hh * inv_i * tq_[d * n + i];
        // All members' statistics are complete after force_job's barrier: every member finds
        // the same deepest overlap and stops after the same step.
        double deepest = 0.0;
        for (const auto& s : stats) deepest = std::max(deepest, s.deepest());
        if (tid == 0) {
          time_ = t_new;
          ++done;
          for (const auto& s : stats) new_contacts += s.new_contacts;
          if (bounded_) {
            ForceStats walls;
            for (const auto& s : stats) walls.add_walls(s);
            if (loaded_) {  // the loaded wall's second half kick
              const core::Vec3 f = walls.wall_force[1] + drive_force(t_new, y);
              top_force_ = {f[0], f[2]};
              double* dof = y + wall_dof_offset();
              dof[2] += hh / set_.top_mass * f[0];
              dof[3] += hh / set_.top_mass * f[2];
            }
            report_wall_impulse(walls, t_new, h);
          }
        }
        if (deepest > set_.max_overlap) {
          if (tid == 0) {
            too_deep = true;
            failed = reduce_stats<false>(stats, tq_.data());
          }
          return;
        }
      }
      if (tid == 0) {
        (void)reduce_stats<false>(stats, tq_.data());
        short_valid_ = short_ok;
        t_short_ = t_short;
      }
    };
    team_->run(job);
    if (error || non_finite || too_deep) short_valid_ = false;
    counters_.steps += done;
    counters_.events += done;
    counters_.force_evaluations += done;
    counters_.collisions += new_contacts;
    if (error) std::rethrow_exception(error);
    if (non_finite) fail_non_finite(t_fail);
    if (too_deep) check_overlap(failed);
  }

  void make_dopri(double h_restart) {
    ydot_.resize(y_.size());
    const double h0 = h_restart > 0.0 ? h_restart : set_.dt;
    dp_ = std::make_unique<Dopri5>(
        y_.size(), y_.data(), time_,
        [this](double t, const double* yy, double* yd) { rhs(t, yy, yd); },
        set_.adaptive ? 0.0 : set_.dt, set_.rtol, set_.atol, h0);
  }

  void rhs(double t, const double* y, double* yd) {
    const std::size_t n = n_;
    ++counters_.force_evaluations;
    std::copy(y + 3 * n, y + 6 * n, yd);
    const ForceStats st = compute<contact::SpringMode::kRate, false>(
        y, t, yd + 3 * n, yd + 6 * n, kSpring ? yd + 9 * n : nullptr, 0.0);
    if (loaded_) {
      const std::size_t o = wall_dof_offset();
      const core::Vec3 f = st.wall_force[1] + drive_force(t, y);
      yd[o] = y[o + 2];
      yd[o + 1] = y[o + 3];
      yd[o + 2] = f[0] / set_.top_mass;
      yd[o + 3] = f[2] / set_.top_mass;
    }
    if constexpr (kSpin) {
      const double inv_i = 1.0 / set_.inertia;
      for (std::size_t q = 0; q < 3 * n; ++q) yd[6 * n + q] *= inv_i;
    }
  }

  void dopri_step(double t_stop) {
    // The list must stay valid at every stage of the coming step: margin of 1.5 h max|c|.
    const std::size_t n = n_;
    double h = set_.adaptive ? dp_->last_step() : set_.dt;
    if (!(h > 0.0)) h = set_.dt;
    h = std::min(h, t_stop - time_);
    double vmax2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double cx = y_[3 * n + i] - box_.shear_rate * y_[2 * n + i];
      const double c2 = cx * cx + y_[4 * n + i] * y_[4 * n + i] + y_[5 * n + i] * y_[5 * n + i];
      vmax2 = std::max(vmax2, c2);
    }
    double d = std::sqrt(max_displacement2(y_.data(), time_)) + 1.5 * h * std::sqrt(vmax2);
    if (loaded_) {  // the loaded wall's travel over the coming step
      const core::Vec3 vw = wall_velocity(1, y_.data());
      d += 1.5 * h * (std::abs(vw[0]) + std::abs(vw[2]));
    }
    if (!std::isfinite(d)) fail_non_finite(time_);
    if (list_invalid(d, time_ + h)) {
      rebuild();
      dp_->resize(y_.size(), y_.data(), time_);
      ydot_.resize(y_.size());
    }
    // Fixed steps: never let the stop time clip a full step (the step size must not depend on
    // where the caller's sample times fall); only the last, partial step is clipped.
    const double stop = set_.adaptive || t_stop - time_ < set_.dt * (1.0 + 1e-9)
                            ? t_stop
                            : time_ + set_.dt * (1.0 + 1e-6);
    const double t_prev = time_;
    time_ = dp_->step(stop);
    ++counters_.steps;
    ++counters_.events;
    const ForceStats st = update_history();
    if (bounded_) report_wall_impulse(st, time_, time_ - t_prev);
    counters_.collisions += st.new_contacts;
    // Always restart from y_n: ARKODE then never reuses a stage value computed before the
    // history changed, and a restart reproduces the same operations (bit-exact restarts).
    dp_->reset(time_);
    check_overlap(st);
  }

  // ---- failures ---------------------------------------------------------------------------
  [[nodiscard]] std::string dt_advice() const {
    const double tc = contact_time_estimate(laws_, std::max(set_.v_char, 1e-6));
    std::ostringstream m;
    m.precision(3);
    m << "the time step dt = " << set_.dt * set_.time_unit << " s is too large for the contact "
      << "stiffness (binary contact time t_c ~ " << tc * set_.time_unit << " s at V ~ "
      << set_.v_char << " sigma/t_u); use dem.dt <= " << std::min(tc / 50.0, 0.25 * set_.dt) * set_.time_unit
      << " s (e.g. t_c/100 = " << tc / 100.0 * set_.time_unit << " s)";
    return m.str();
  }
  /// Throws when st's deepest overlap exceeds dem.max_overlap, naming the pair (grains, or a
  /// grain and a wall particle or backstop). `initial`: found in the state the engine was given
  /// (a state from elsewhere, not the time step, is then the cause).
  void check_overlap(const ForceStats& st, bool initial = false) const {
    if (st.deepest() <= set_.max_overlap) return;
    const std::string advice =
        initial ? "the initial state overlaps more than dem.max_overlap allows (hard spheres "
                  "touch without overlap; relax the state or raise dem.max_overlap)"
                : dt_advice();
    if (st.max_wall_overlap > set_.max_overlap && st.max_wall_overlap >= st.max_overlap) {
      std::int64_t i = 0;
      while (wlist_.offsets[static_cast<std::size_t>(i) + 1] <= st.worst_wall) ++i;
      const std::int32_t code = wlist_.code[static_cast<std::size_t>(st.worst_wall)];
      std::ostringstream m;
      m.precision(4);
      m << "dem: overlap " << st.max_wall_overlap << " sigma between particle " << i << " and "
        << (code_wall(code) == 0 ? "the bottom" : "the top") << " wall's "
        << (code_site(code) < 0 ? std::string("backstop")
                                : "wall particle " + std::to_string(code_site(code)))
        << " at t = " << time_ << " exceeds dem.max_overlap = " << set_.max_overlap << ": "
        << advice;
      throw core::SimulationError(m.str());
    }
    if (st.max_overlap <= set_.max_overlap) return;
    std::int64_t i = 0;
    while (list_.offsets[static_cast<std::size_t>(i) + 1] <= st.worst_pair) ++i;
    std::ostringstream m;
    m.precision(4);
    m << "dem: overlap " << st.max_overlap << " sigma between particles " << i << " and "
      << list_.partner[static_cast<std::size_t>(st.worst_pair)] << " at t = " << time_
      << " exceeds dem.max_overlap = " << set_.max_overlap << ": " << advice;
    throw core::SimulationError(m.str());
  }
  [[noreturn]] void fail_non_finite(double t) const {
    throw core::SimulationError("dem: non-finite positions at t = " + std::to_string(t) + ": " +
                                dt_advice());
  }

  Model model_;
  Model site_model_, plane_model_;  ///< against a wall particle, against a backstop
  ReducedLaws laws_;
  EngineSettings set_;
  std::unique_ptr<ThreadTeam> team_;  ///< the force loop's threads (set_.threads members)
  std::size_t n_ = 0;
  LeBox box_;
  double time_ = 0.0, t_ref_ = 0.0, offset_ref_ = 0.0;
  std::vector<double> y_, f_, tq_, x_ref_, ydot_;
  std::vector<double> le_shift_;
  std::vector<core::Int3> image_;
  std::vector<std::uint8_t> species_;
  NeighbourList list_;
  std::vector<std::uint8_t> active_;
  std::vector<double> damping_;
  std::vector<std::size_t> bounds_;
  std::vector<std::vector<double>> buffers_;
  std::vector<Shortlist> shortlists_;  ///< one per thread (verlet_steps)
  /// One member's scratch of verlet_rows: a chunk of shortlisted pairs, its contacts' inputs
  /// and outputs.
  struct LaneScratch {
    static constexpr int kChunk = 64;
    std::size_t p[kChunk], i[kChunk], j[kChunk];
    int c[kChunk];
    contact::VerletIn<kChunk> in;
    contact::VerletOut<kChunk> out;
  };
  std::vector<std::unique_ptr<LaneScratch>> lane_scratch_;  ///< one per thread
  /// Velocity Verlet's force loop (see force_kernel_from_env).
  ForceKernel kernel_ = ForceKernel::kPairwise;
  std::vector<double> x_short_ref_;    ///< positions when the shortlists were built (as y's)
  double t_short_ = 0.0;               ///< and the time
  bool short_valid_ = false;           ///< false after any rebuild of the list, load or restore
  std::unique_ptr<Dopri5> dp_;
  core::EngineCounters counters_;
  std::int64_t builds_ = 0;
  double last_max_overlap_ = 0.0;
  std::vector<core::Observer*> observers_;
  core::ParticleState state_;
  // Between walls (bounded_): the state's box as given (apparent shear rate, flow offset, wall
  // shifts), the walls, their contact list and its history (springs in y after the pairs'),
  // the wall particles' wrapped x at the list's build, and gravity.
  core::Box box0_;
  bool bounded_ = false;
  WallGeometry walls_;
  WallList wlist_;
  std::vector<std::uint8_t> wactive_;
  std::vector<double> wdamp_;
  std::array<std::vector<double>, 2> site_x_ref_;
  std::array<WallPose, 2> pose_ref_{};  ///< the walls' poses at the list's build
  core::Vec3 gravity_ = core::Vec3::Zero();
  bool loaded_ = false;                 ///< the top wall is under load (DOFs at the end of y)
  std::array<double, 2> top_force_{0.0, 0.0};  ///< total force (x, z) on it at the last step
};

}  // namespace granular::dem
