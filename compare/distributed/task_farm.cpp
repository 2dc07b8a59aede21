#include "compare/distributed/task_farm.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <ctime>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "compare/distributed/process_group.hpp"
#include "compare/progress.hpp"
#include "compare/validation/runner.hpp"
#include "sim/core/interrupt.hpp"

#ifdef GRANULAR_HAVE_MPI
#include <mpi.h>
#endif

namespace granular::compare::distributed {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// A finished attempt on some process.
struct Completion {
  std::size_t task = 0;
  TaskStatus status = TaskStatus::kFailed;
  std::string text;
  double wall_s = 0.0;
  std::string host;  ///< where it ran
};

// ---- claims: a started task leaves DIR/<id>.claim until its outcome is recorded ----

fs::path claim_path(const std::string& dir, const std::string& id) { return fs::path(dir) / (id + ".claim"); }

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void write_claim(const std::string& dir, const FarmTask& t, const Placement& where) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  const json j = {{"id", t.id}, {"label", t.label}, {"rank", where.rank}, {"ranks", where.size},
                  {"host", where.host}, {"pid", static_cast<long>(getpid())}, {"started", utc_now()}};
  const fs::path p = claim_path(dir, t.id), tmp = p.string() + ".tmp" + std::to_string(getpid());
  {
    std::ofstream f(tmp);
    f << j.dump() << "\n";
    if (!f) throw std::runtime_error("cannot write the claim file '" + tmp.string() + "'");
  }
  fs::rename(tmp, p);
}

void remove_claim(const std::string& dir, const std::string& id) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::remove(claim_path(dir, id), ec);
}

/// What a claim left by an earlier invocation says, as a sentence (empty if there is none).
std::string stale_claim(const std::string& dir, const FarmTask& t) {
  if (dir.empty()) return "";
  std::ifstream f(claim_path(dir, t.id));
  if (!f) return "";
  std::ostringstream o;
  o << "run " << t.label << " [" << t.id << "] ";
  try {
    const json j = json::parse(f);
    o << "was started on " << j.value("host", "?") << " by rank " << j.value("rank", -1) << " of "
      << j.value("ranks", 0) << " (pid " << j.value("pid", 0L) << ") at " << j.value("started", "?");
  } catch (const json::exception&) {
    o << "was started by an earlier invocation";
  }
  o << " and never finished (the process was killed or its job ended); running it again";
  return o.str();
}

// ---- the compute threads of one process ----

class LocalPool {
 public:
  LocalPool(int threads, std::function<Completion(std::size_t)> run) : run_(std::move(run)) {
    for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { loop(); });
  }
  LocalPool(const LocalPool&) = delete;
  LocalPool& operator=(const LocalPool&) = delete;
  ~LocalPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing_ = true;
    }
    work_cv_.notify_all();
    for (auto& t : threads_) t.join();
  }
  [[nodiscard]] int threads() const { return static_cast<int>(threads_.size()); }
  void submit(std::size_t task) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(task);
      ++in_flight_;
    }
    work_cv_.notify_one();
  }
  [[nodiscard]] bool busy() {
    std::lock_guard<std::mutex> lock(mutex_);
    return in_flight_ > 0;
  }
  std::vector<Completion> take_completed() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Completion> out(std::make_move_iterator(done_.begin()), std::make_move_iterator(done_.end()));
    done_.clear();
    return out;
  }
  /// Waits until a task completes or `seconds` pass.
  void wait(double seconds) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return !done_.empty(); });
  }

 private:
  void loop() {
    for (;;) {
      std::size_t task = 0;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        work_cv_.wait(lock, [this] { return closing_ || !queue_.empty(); });
        if (queue_.empty()) return;
        task = queue_.front();
        queue_.pop_front();
      }
      Completion c = run_(task);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        done_.push_back(std::move(c));
        --in_flight_;
      }
      done_cv_.notify_all();
    }
  }
  std::function<Completion(std::size_t)> run_;
  std::mutex mutex_;
  std::condition_variable work_cv_, done_cv_;
  std::deque<std::size_t> queue_;
  std::vector<Completion> done_;
  int in_flight_ = 0;
  bool closing_ = false;
  std::vector<std::thread> threads_;
};

Completion attempt(const FarmTask& t, std::size_t index, const Execute& execute, const Placement& where,
                   const std::string& claim_dir) {
  Completion c;
  c.task = index;
  c.host = where.host;
  const auto t0 = Clock::now();
  try {
    write_claim(claim_dir, t, where);
    if (std::optional<std::string> r = execute(index, where)) {
      c.status = TaskStatus::kDone;
      c.text = std::move(*r);
    } else {
      c.status = TaskStatus::kInterrupted;
      c.text = "interrupted";
    }
  } catch (const core::Interrupted& e) {
    c.status = TaskStatus::kInterrupted;
    c.text = e.what();
  } catch (const std::exception& e) {
    c.status = TaskStatus::kFailed;
    c.text = e.what();
  }
  c.wall_s = seconds_since(t0);
  return c;
}

// ---- messages between rank 0 and the others (only the main threads call MPI) ----

enum Tag : int { kReady = 11, kHeartbeat, kResult, kAssign, kInterrupt, kStop };

std::string encode(const Completion& c) {
  std::ostringstream o;
  o.precision(17);
  o << c.task << ' ' << static_cast<int>(c.status) << ' ' << c.wall_s << ' ' << c.host << '\n' << c.text;
  return o.str();
}

Completion decode(const std::string& s) {
  Completion c;
  const std::size_t nl = s.find('\n');
  std::istringstream head(s.substr(0, nl));
  int status = 0;
  head >> c.task >> status >> c.wall_s >> c.host;
  if (!head || nl == std::string::npos) throw std::runtime_error("damaged result message");
  c.status = static_cast<TaskStatus>(status);
  c.text = s.substr(nl + 1);
  return c;
}

#ifdef GRANULAR_HAVE_MPI
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI error in ") + what);
}
void send_int(int dest, int tag, long value) {
  check(MPI_Send(&value, 1, MPI_LONG, dest, tag, MPI_COMM_WORLD), "MPI_Send");
}
void send_text(int dest, int tag, const std::string& s) {
  check(MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD), "MPI_Send");
}
struct Message {
  int source = -1;
  int tag = 0;
  long value = 0;
  std::string text;
};
/// The next message from `source` (MPI_ANY_SOURCE: anyone), if one is waiting.
std::optional<Message> poll(int source) {
  int flag = 0;
  MPI_Status st;
  check(MPI_Iprobe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
  if (!flag) return std::nullopt;
  Message m;
  m.source = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  if (m.tag == kResult) {
    int n = 0;
    MPI_Get_count(&st, MPI_CHAR, &n);
    m.text.resize(static_cast<std::size_t>(n));
    check(MPI_Recv(m.text.data(), n, MPI_CHAR, m.source, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  } else {
    check(MPI_Recv(&m.value, 1, MPI_LONG, m.source, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  }
  return m;
}
/// All ranks: the same task ids in the same order? (collective)
void check_same_plan(const std::vector<FarmTask>& tasks, const ProcessGroup& g) {
  std::string ids;
  for (const auto& t : tasks) ids += t.id + "\n";
  const std::uint64_t h = std::stoull(validation::fnv1a_hex(ids), nullptr, 16);
  std::uint64_t root_h = h;
  check(MPI_Bcast(&root_h, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "MPI_Bcast");
  int differs = root_h != h ? 1 : 0, any = 0;
  check(MPI_Allreduce(&differs, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
  if (any)
    throw std::runtime_error(
        "the ranks planned different runs (rank " + std::to_string(g.rank) + " " +
        (differs ? "differs from" : "agrees with") +
        " rank 0): they must read the same inputs and the same output directory (a file system "
        "shared by every node)");
}
#endif

// ---- rank 0 ----

struct RankState {
  int free = 0;
  std::set<std::size_t> busy;
  Clock::time_point last = Clock::now();
  bool lost = false;
};

std::vector<TaskOutcome> run_root(const std::vector<FarmTask>& tasks, const Execute& execute,
                                  const OnOutcome& on_outcome, const FarmOptions& opt,
                                  const ProcessGroup& g) {
  const auto say = [&](const std::string& s) {
    if (opt.say) opt.say(s);
  };
  const std::size_t n = tasks.size();
  enum class State { kWaiting, kRunning, kResolved };
  std::vector<State> state(n, State::kWaiting);
  std::vector<TaskOutcome> out(n);
  std::size_t resolved = 0;
  for (const auto& t : tasks)
    if (const std::string s = stale_claim(opt.claim_dir, t); !s.empty()) {
      say(s);
      remove_claim(opt.claim_dir, t.id);
    }

  const Placement here{0, g.size, g.host};
  LocalPool pool(opt.threads, [&](std::size_t i) { return attempt(tasks[i], i, execute, here, opt.claim_dir); });
  std::vector<RankState> ranks(static_cast<std::size_t>(g.size));
  ranks[0].free = pool.threads();
  std::vector<Placement> placed(n);

  auto resolve = [&](std::size_t i, TaskOutcome o) {
    state[i] = State::kResolved;
    ++resolved;
    remove_claim(opt.claim_dir, tasks[i].id);
    out[i] = std::move(o);
    if (on_outcome) on_outcome(i, out[i]);
  };
  auto complete = [&](const Completion& c, int rank) {
    if (c.task >= n) throw std::runtime_error("a rank reported an unknown task");
    ranks[static_cast<std::size_t>(rank)].busy.erase(c.task);
    if (state[c.task] == State::kResolved) return;  // a late answer of a rank declared lost
    TaskOutcome o;
    o.status = c.status;
    o.text = c.text;
    o.where = {rank, g.size, c.host};
    o.attempts = out[c.task].attempts;
    o.wall_s = c.wall_s;
    resolve(c.task, std::move(o));
  };
  const std::vector<std::size_t> order = start_order(tasks);
  bool stopping = false;
  while (resolved < n) {
    bool progress = false;
#ifdef GRANULAR_HAVE_MPI
    if (g.size > 1)
      while (std::optional<Message> m = poll(MPI_ANY_SOURCE)) {
        progress = true;
        RankState& r = ranks[static_cast<std::size_t>(m->source)];
        r.last = Clock::now();
        if (m->tag == kReady) {
          if (!r.lost) r.free += static_cast<int>(m->value);
        } else if (m->tag == kResult) {
          complete(decode(m->text), m->source);
        }
      }
#endif
    for (const Completion& c : pool.take_completed()) {
      progress = true;
      ++ranks[0].free;
      complete(c, 0);
    }
    // A task whose source did not succeed cannot start; the caller retries both next time.
    for (std::size_t i = 0; i < n; ++i) {
      const int a = tasks[i].after;
      if (state[i] == State::kWaiting && a >= 0 && state[static_cast<std::size_t>(a)] == State::kResolved &&
          out[static_cast<std::size_t>(a)].status != TaskStatus::kDone) {
        TaskOutcome o;
        o.status = TaskStatus::kFailed;
        o.text = "the run it starts from (" + tasks[static_cast<std::size_t>(a)].label + ") did not finish";
        resolve(i, std::move(o));
        progress = true;
      }
    }
    if (core::interrupt_requested() && !stopping) {
      stopping = true;
#ifdef GRANULAR_HAVE_MPI
      for (int r = 1; r < g.size; ++r)
        if (!ranks[static_cast<std::size_t>(r)].lost) send_int(r, kInterrupt, 0);
#endif
      say("stop requested: no more runs start; the running ones end at their next safe point");
    }
    if (stopping) {
      for (std::size_t i = 0; i < n; ++i)
        if (state[i] == State::kWaiting) resolve(i, TaskOutcome{});
    } else {
      for (const std::size_t i : order) {
        if (state[i] != State::kWaiting) continue;
        const int a = tasks[i].after;
        if (a >= 0 && state[static_cast<std::size_t>(a)] != State::kResolved) continue;
        int best = -1;
        for (int r = 0; r < g.size; ++r) {
          const RankState& rs = ranks[static_cast<std::size_t>(r)];
          if (!rs.lost && rs.free > 0 && (best < 0 || rs.free > ranks[static_cast<std::size_t>(best)].free))
            best = r;
        }
        if (best < 0) break;
        RankState& rs = ranks[static_cast<std::size_t>(best)];
        --rs.free;
        state[i] = State::kRunning;
        ++out[i].attempts;
        placed[i] = {best, g.size, best == 0 ? g.host : "rank " + std::to_string(best)};
        progress = true;
        if (best == 0) {
          pool.submit(i);
        } else {
#ifdef GRANULAR_HAVE_MPI
          rs.busy.insert(i);
          rs.last = Clock::now();
          send_int(best, kAssign, static_cast<long>(i));
#endif
        }
      }
    }
    // A rank that holds tasks and has been silent too long is lost; its tasks go elsewhere.
    for (int r = 1; r < g.size; ++r) {
      RankState& rs = ranks[static_cast<std::size_t>(r)];
      if (rs.lost || rs.busy.empty() || seconds_since(rs.last) < opt.rank_timeout_s) continue;
      rs.lost = true;
      rs.free = 0;
      std::string names;
      for (const std::size_t i : rs.busy) names += (names.empty() ? "" : ", ") + tasks[i].label;
      say("rank " + std::to_string(r) + " has been silent for " + std::to_string(static_cast<int>(opt.rank_timeout_s)) +
          " s (killed, out of memory, or its node lost): it is given no more runs; its run" +
          (rs.busy.size() > 1 ? "s " : " ") + names + " " +
          (stopping ? "will not be retried (stop requested)" : "goes to another rank if attempts remain"));
      for (const std::size_t i : rs.busy) {
        if (state[i] != State::kRunning) continue;
        if (out[i].attempts < opt.max_attempts && !stopping) {
          state[i] = State::kWaiting;
        } else {
          TaskOutcome o;
          o.status = TaskStatus::kLost;
          o.text = "its rank was lost in each of " + std::to_string(out[i].attempts) + " attempts (the last: rank " +
                   std::to_string(r) + ")";
          o.where = placed[i];
          o.attempts = out[i].attempts;
          resolve(i, std::move(o));
        }
      }
      rs.busy.clear();
      progress = true;
    }
    if (!progress) pool.wait(0.02);
  }
#ifdef GRANULAR_HAVE_MPI
  // STOP carries 1 when a rank was lost: then no survivor waits in MPI_Finalize.
  const bool any_lost = std::any_of(ranks.begin(), ranks.end(), [](const RankState& r) { return r.lost; });
  for (int r = 1; r < g.size; ++r)
    if (!ranks[static_cast<std::size_t>(r)].lost) send_int(r, kStop, any_lost ? 1 : 0);
  if (any_lost) skip_finalize_at_exit();
#endif
  return out;
}

// ---- the other ranks ----

#ifdef GRANULAR_HAVE_MPI
void run_worker(const std::vector<FarmTask>& tasks, const Execute& execute, const FarmOptions& opt,
                const ProcessGroup& g) {
  const Placement here{g.rank, g.size, g.host};
  LocalPool pool(opt.threads, [&](std::size_t i) { return attempt(tasks[i], i, execute, here, opt.claim_dir); });
  send_int(0, kReady, pool.threads());
  auto last_beat = Clock::now();
  bool stop = false;
  for (;;) {
    while (std::optional<Message> m = poll(0)) {
      if (m->tag == kAssign) {
        if (m->value < 0 || static_cast<std::size_t>(m->value) >= tasks.size())
          throw std::runtime_error("rank 0 assigned an unknown task");
        pool.submit(static_cast<std::size_t>(m->value));
      } else if (m->tag == kInterrupt) {
        core::request_interrupt();
      } else if (m->tag == kStop) {
        stop = true;
        if (m->value == 1) skip_finalize_at_exit();
        if (pool.busy()) core::request_interrupt();  // a run rank 0 no longer waits for
      }
    }
    if (stop) {
      while (pool.busy()) pool.wait(0.1);
      return;
    }
    for (const Completion& c : pool.take_completed()) {
      send_text(0, kResult, encode(c));
      send_int(0, kReady, 1);
      last_beat = Clock::now();
    }
    if (pool.busy() && seconds_since(last_beat) >= opt.heartbeat_s) {
      send_int(0, kHeartbeat, 0);
      last_beat = Clock::now();
    }
    pool.wait(0.02);
  }
}
#endif

}  // namespace

const char* status_name(TaskStatus s) {
  switch (s) {
    case TaskStatus::kNotRun: return "not run";
    case TaskStatus::kDone: return "done";
    case TaskStatus::kFailed: return "failed";
    case TaskStatus::kInterrupted: return "interrupted";
    case TaskStatus::kLost: return "lost";
  }
  return "?";
}

std::vector<std::size_t> start_order(const std::vector<FarmTask>& tasks) {
  std::vector<std::size_t> order(tasks.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return tasks[a].cost > tasks[b].cost; });
  return order;
}

std::vector<TaskOutcome> run_farm(const std::vector<FarmTask>& tasks, const Execute& execute,
                                  const OnOutcome& on_outcome, const FarmOptions& options) {
  for (const auto& t : tasks)
    if (t.after >= static_cast<int>(tasks.size())) throw std::invalid_argument("task '" + t.id + "' starts from an unknown task");
  const ProcessGroup& g = process_group();
#ifdef GRANULAR_HAVE_MPI
  if (g.size > 1) {
    check_same_plan(tasks, g);
    if (!g.root()) {
      run_worker(tasks, execute, options, g);
      return {};
    }
  }
#endif
  return run_root(tasks, execute, on_outcome, options, g);
}

}  // namespace granular::compare::distributed
