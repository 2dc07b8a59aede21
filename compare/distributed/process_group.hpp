#pragma once
/// @file process_group.hpp
/// The processes one command runs on: this process alone, or the ranks of an MPI job when the
/// program was started by an MPI launcher (mpirun, mpiexec, srun) and built with MPI
/// (GRANULAR_MPI). MPI is initialised on first use and finalised at exit; a program started
/// without a launcher never initialises it, so the one-process path has no MPI cost.
#include <functional>
#include <string>

namespace granular::compare::distributed {

struct ProcessGroup {
  int rank = 0;
  int size = 1;
  std::string host;            ///< this process's host name
  bool mpi = false;            ///< MPI is initialised (a launcher started this process)
  [[nodiscard]] bool root() const { return rank == 0; }
};

/// True when an MPI launcher started this process (its environment names a rank). Cheap; does
/// not initialise anything.
[[nodiscard]] bool launched_by_mpi();

/// This process's group. Under an MPI launcher, initialises MPI (MPI_THREAD_FUNNELED: only the
/// calling thread ever calls MPI) on first call; throws std::runtime_error if this build has no
/// MPI, naming the option that enables it.
const ProcessGroup& process_group();

/// Number of ranks the launcher announced (1 without a launcher), from the environment only.
[[nodiscard]] int launcher_size();

/// Runs `step` on rank 0 only, then tells every rank how it went: a throw on rank 0 is rethrown
/// on every rank as std::runtime_error with the same message, so no rank waits for a rank 0 that
/// gave up (collective). Without MPI it just runs `step`.
void on_root_then_share(const std::function<void()>& step);

/// For a command that fails on one rank: ends the whole MPI job with `code` (MPI_Abort), so the
/// other ranks do not wait for it. Does nothing unless MPI is initialised with several ranks.
void abort_job_if_distributed(int code);

/// After a rank was lost, MPI_Finalize can wait for it forever (the closing fence of OpenMPI
/// 4.1): the survivors then end without it, which `mpirun --enable-recovery` accepts.
void skip_finalize_at_exit();

/// Whether this build was compiled with MPI.
[[nodiscard]] bool built_with_mpi();

}  // namespace granular::compare::distributed
