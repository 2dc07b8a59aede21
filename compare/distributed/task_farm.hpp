#pragma once
/// @file task_farm.hpp
/// Independent runs spread over threads and MPI ranks: the one scheduler of `granular validate`
/// and `granular sweep`.
///
/// Every rank calls run_farm with the same task list (each plans from the same inputs; rank 0
/// checks that the lists agree). Rank 0 hands out tasks one at a time, the longest expected run
/// first and a task only after the task it starts from has succeeded (dynamic assignment: a rank
/// that finishes early takes the next). Each process runs up to `threads` tasks at once on its own
/// compute threads; its main thread alone talks MPI. A result is a text (a JSON record) sent to
/// rank 0, which passes it to `on_outcome` in the order the tasks finish: rank 0 writes every
/// file of the cache and the report, so the output is that of a one-process run.
///
/// Failures:
///   - A task that throws fails with the exception's message; the others go on.
///   - A rank that falls silent (no heartbeat for `rank_timeout_s` while it holds a task: killed,
///     out of memory, its node lost) is reported; its tasks go to other ranks, up to
///     `max_attempts` in all, then are reported as lost. Only a launcher that lets the other ranks
///     live on makes this possible (OpenMPI 4: `mpirun --enable-recovery`, tested; Slurm's
///     `srun --no-kill` is meant to); by default the launcher ends the whole job. After a loss
///     the survivors end without MPI_Finalize, whose closing fence can wait for the dead rank.
///   - When the whole job ends (the launcher, a node of rank 0, Slurm's time limit), every task
///     that had started leaves a claim file in `claim_dir`; the next invocation reports each
///     claim (host, rank, pid, start time) and runs the task again. Finished tasks are cached by
///     the caller, so a rerun does only what is missing.
///   - A stop request (SIGINT/SIGTERM, core::request_interrupt) on rank 0 reaches every rank: no
///     task starts any more, running ones end as their engines allow (kInterrupted).
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace granular::compare::distributed {

struct FarmTask {
  std::string id;      ///< stable name (a run key, a sweep point): claims and the log use it
  std::string label;   ///< what the log calls it
  double cost = 1.0;   ///< expected cost (any unit): the larger starts first
  int after = -1;      ///< index of a task that must succeed before this one starts; -1: none
};

enum class TaskStatus { kNotRun, kDone, kFailed, kInterrupted, kLost };
const char* status_name(TaskStatus s);

/// Where a task runs.
struct Placement {
  int rank = 0;
  int size = 1;        ///< ranks in the job
  std::string host;
};

struct TaskOutcome {
  TaskStatus status = TaskStatus::kNotRun;
  std::string text;    ///< kDone: the result; otherwise what went wrong
  Placement where;     ///< of the last attempt
  int attempts = 0;
  double wall_s = 0.0; ///< of the last attempt
};

struct FarmOptions {
  int threads = 1;                ///< tasks at once per process
  double heartbeat_s = 2.0;       ///< a rank holding a task reports this often
  double rank_timeout_s = 120.0;  ///< silence after which rank 0 declares a rank lost
  int max_attempts = 2;           ///< attempts per task when ranks are lost
  std::string claim_dir;          ///< claims of started tasks (empty: none kept)
  std::function<void(const std::string&)> say;  ///< farm messages (one line each); may be empty
};

/// Runs a task; called on a compute thread of the process it was given to. Returns the result,
/// or nullopt if it was interrupted (a throw of core::Interrupted counts so too); any other
/// exception fails the task with its message.
using Execute = std::function<std::optional<std::string>(std::size_t task, const Placement& where)>;
/// Receives each resolved task on rank 0's calling thread, in the order they finish.
using OnOutcome = std::function<void(std::size_t task, const TaskOutcome& outcome)>;

/// Runs the tasks over this process's group (process_group()). On rank 0, returns the outcome of
/// every task (kNotRun for those never started after a stop request); on the other ranks,
/// returns an empty vector once rank 0 lets them go. Throws std::runtime_error on rank 0 if the
/// ranks planned different task lists.
std::vector<TaskOutcome> run_farm(const std::vector<FarmTask>& tasks, const Execute& execute,
                                  const OnOutcome& on_outcome, const FarmOptions& options);

/// The indices of `tasks` in start order: by decreasing cost, ties by index.
std::vector<std::size_t> start_order(const std::vector<FarmTask>& tasks);

}  // namespace granular::compare::distributed
